// Turntable frame scheduling, naming, resuming, interrupted writes, GIF and MP4 assembly.
#include "renderer/turntable.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "renderer/atomic_file.h"
#include "renderer/embree_device.h"
#include "renderer/image_output.h"
#include "scenes/builtin_characters.h"
#include "skinning/character.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;

// A fresh empty folder under the build tree, named after the running test.
fs::path test_folder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path folder = fs::path(SKINRAY_BINARY_DIR) / "turntable_test_output" /
                          (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

std::vector<int> iota(int first, int last, int step = 1) {
  std::vector<int> v;
  for (int i = first; i <= last; i += step) v.push_back(i);
  return v;
}

TEST(SelectFrames, AllFramesByDefault) {
  EXPECT_EQ(select_frames({.frame_count = 24}), iota(0, 23));
  EXPECT_EQ(select_frames({.frame_count = 1}), std::vector<int>{0});
}

TEST(SelectFrames, RangeIsInclusive) {
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "3-7"}), iota(3, 7));
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "23-23"}), std::vector<int>{23});
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "0-23"}), iota(0, 23));
}

TEST(SelectFrames, ShardTakesEveryNthFrameStartingAtK) {
  EXPECT_EQ(select_frames({.frame_count = 10, .shard = "0/3"}), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(select_frames({.frame_count = 10, .shard = "2/3"}), (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(select_frames({.frame_count = 10, .shard = "0/1"}), iota(0, 9));
  EXPECT_TRUE(select_frames({.frame_count = 2, .shard = "3/4"}).empty());
}

TEST(SelectFrames, ShardsPartitionTheFrames) {
  for (int count : {1, 2, 3, 7}) {
    std::vector<int> seen(50, 0);
    for (int k = 0; k < count; ++k)
      for (int f : select_frames(
               {.frame_count = 50, .shard = std::to_string(k) + "/" + std::to_string(count)}))
        ++seen[f];
    for (int f = 0; f < 50; ++f) EXPECT_EQ(seen[f], 1) << "frame " << f << " shards " << count;
  }
}

TEST(SelectFrames, RangeAndShardCombine) {
  // Shards go by the frame index, so the same shard of a range is a subset of the whole shard.
  EXPECT_EQ(select_frames({.frame_count = 24, .range = "5-14", .shard = "1/4"}),
            (std::vector<int>{5, 9, 13}));
}

TEST(SelectFrames, BadInputNamesTheOption) {
  const auto message = [](const FrameSelection& s) {
    try {
      select_frames(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({.frame_count = 0}).find("--frames"), std::string::npos);
  EXPECT_NE(message({.frame_count = 24, .range = "7-3"}).find("--range 7-3"), std::string::npos);
  EXPECT_NE(message({.frame_count = 24, .range = "0-24"}).find("past the last frame 23"),
            std::string::npos);
  for (const char* bad : {"5", "a-b", "-3", "3-", "1-2-3", "1.5-3", " 1-3", "1--3"}) {
    EXPECT_NE(message({.frame_count = 24, .range = bad}).find("expected A-B"), std::string::npos)
        << bad;
  }
  for (const char* bad : {"1", "a/b", "1/0", "/2", "1/", "-1/2"})
    EXPECT_NE(message({.frame_count = 24, .shard = bad}).find("expected K/N"), std::string::npos)
        << bad;
  EXPECT_NE(message({.frame_count = 24, .shard = "4/4"}).find("K must be below N"),
            std::string::npos);
}

TEST(FrameNames, FourDigitsAtLeast) {
  EXPECT_EQ(frame_file_name(0), "frame_0000.png");
  EXPECT_EQ(frame_file_name(42), "frame_0042.png");
  EXPECT_EQ(frame_file_name(12345), "frame_12345.png");
  EXPECT_EQ(frame_path("out", 7), fs::path("out") / "frame_0007.png");
}

TEST(FramesToRender, SkipsFramesWithAFinalFileOnly) {
  const fs::path folder = test_folder();
  std::ofstream(frame_path(folder, 1)) << "x";
  std::ofstream(frame_path(folder, 3)) << "x";
  // A temporary left by an interrupted writer does not count as the frame.
  std::ofstream(folder / ".frame_0002.tmp123-0.png") << "partial";
  const std::vector<int> frames = iota(0, 4);
  EXPECT_EQ(frames_to_render(folder, frames), (std::vector<int>{0, 2, 4}));
}

TEST(FramesToRender, AFrameKilledMidWriteLeavesNoFinalFile) {
  const fs::path folder = test_folder();
  const fs::path final_path = frame_path(folder, 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Writes half a frame through AtomicOutput, as the renderer does, and dies before commit.
    AtomicOutput output(final_path);
    std::ofstream(output.temp_path(), std::ios::binary) << std::string(5000, 'p');
    ::raise(SIGKILL);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(fs::exists(final_path));
  int temporaries = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    EXPECT_EQ(entry.path().filename().string().rfind(".frame_0000.tmp", 0), 0u);
    ++temporaries;
  }
  EXPECT_EQ(temporaries, 1);  // the killed writer's temporary, under a hidden name
  EXPECT_EQ(frames_to_render(folder, std::vector<int>{0}), std::vector<int>{0});
}

TEST(TurntableMotion, AnimationPlaysOnceAndCameraTurns) {
  const TurntableMotion motion{.frame_count = 8,
                               .start_time = 0.5,
                               .end_time = 2.5,
                               .azimuth0_deg = 30.0f,
                               .orbit_deg = 360.0f};
  EXPECT_DOUBLE_EQ(motion.time(0), 0.5);
  EXPECT_DOUBLE_EQ(motion.time(4), 1.5);
  EXPECT_DOUBLE_EQ(motion.time(7), 0.5 + 2.0 * 7 / 8);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(0), 30.0f);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(2), 120.0f);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(7), 30.0f + 315.0f);
}

TEST(TurntableMotion, HoldTimeFreezesThePose) {
  TurntableMotion motion{.frame_count = 4, .start_time = 0.0, .end_time = 2.0, .hold_time = 0.75};
  motion.orbit_deg = 90.0f;
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(motion.time(k), 0.75);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(3), 30.0f + 67.5f);
}

TEST(TurntableViews, SameDistanceEveryFrameAndTheBoxAlwaysInside) {
  const Box box{{-1.0f, 0.0f, -0.3f}, {1.0f, 2.5f, 0.3f}};  // wide and flat: framing varies
  const TurntableMotion motion{.frame_count = 12, .azimuth0_deg = 10.0f, .orbit_deg = 360.0f};
  RenderSettings settings;
  settings.width = 64, settings.height = 48;
  const std::vector<FrameView> views = turntable_views(box, motion, settings);
  ASSERT_EQ(views.size(), 12u);
  const glm::vec3 center = 0.5f * (box.lo + box.hi);
  const float distance = glm::length(views[0].camera.position - center);
  const float tan_v = std::tan(glm::radians(settings.framing.vertical_fov_deg) * 0.5f);
  const float tan_h = tan_v * 64.0f / 48.0f;
  float tightest = 0.0f;  // largest projected corner over frames, as a share of the half-view
  for (int k = 0; k < 12; ++k) {
    const Camera& camera = views[k].camera;
    EXPECT_NEAR(glm::length(camera.position - center), distance, 1e-4f * distance) << k;
    // The camera looks at the centre from the frame's azimuth (0 looks along -Z).
    const float azimuth = glm::radians(10.0f + 30.0f * k);
    EXPECT_NEAR(-camera.forward.x / -camera.forward.z, std::tan(azimuth), 1e-3f) << k;
    EXPECT_NEAR(glm::length(glm::cross(camera.forward, glm::normalize(center - camera.position))),
                0.0f, 1e-5f);
    EXPECT_EQ(views[k].lights.size(), 3u);
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 p(corner & 1 ? box.hi.x : box.lo.x, corner & 2 ? box.hi.y : box.lo.y,
                        corner & 4 ? box.hi.z : box.lo.z);
      const glm::vec3 d = p - camera.position;
      const float depth = glm::dot(d, camera.forward);
      ASSERT_GT(depth, 0.0f);
      const float x = std::abs(glm::dot(d, camera.right)) / (depth * tan_h);
      const float y = std::abs(glm::dot(d, camera.up)) / (depth * tan_v);
      EXPECT_LT(x, 1.0f) << "frame " << k << " corner " << corner;
      EXPECT_LT(y, 1.0f) << "frame " << k << " corner " << corner;
      tightest = std::max({tightest, x, y});
    }
  }
  // Not simply far away: in the widest frame the box touches the margin.
  EXPECT_NEAR(tightest, 1.0f / settings.framing.margin, 0.01f);
}

TEST(AnimationBounds, IsTheUnionOfThePosedBoundsAtTheTimes) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const std::vector<double> times = {0.0, 0.3, 0.7, 1.1};
  const Box box = animation_bounds(prepared, 0, times);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (double t : times) {
    const PosedCharacter posed = pose_character(prepared, sample_frame_pose(arm, 0, t), {});
    for (const PosedPart& part : posed.parts)
      for (std::size_t i = 0; i < part.positions.size(); ++i) {
        lo = glm::min(lo, part.positions[i]);
        hi = glm::max(hi, part.positions[i]);
      }
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_FLOAT_EQ(box.lo[c], lo[c]) << c;
    EXPECT_FLOAT_EQ(box.hi[c], hi[c]) << c;
  }
  // The bending arm sweeps more than its rest pose covers.
  const Box rest = animation_bounds(prepared, 0, std::vector<double>{0.0});
  EXPECT_GT(glm::length(box.hi - box.lo), glm::length(rest.hi - rest.lo) * 1.01f);
}

TEST(RenderTurntable, NothingLeavesTheImageAndEveryFrameIsRendered) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const fs::path folder = test_folder();
  TurntableJob job;
  job.prepared = &prepared;
  job.animation = 0;
  job.motion = {.frame_count = 8,
                .start_time = arm.animations[0].start_time(),
                .end_time = arm.animations[0].end_time()};
  job.settings.width = 64, job.settings.height = 48, job.settings.spp = 1;
  job.folder = folder;
  job.frames = {0, 1, 2, 3, 4, 5, 6, 7};
  const EmbreeDevice device;
  TurntableProgress progress(8, false);
  const TurntableResult result = render_turntable(device, job, &progress);
  EXPECT_EQ(result.rendered, 8);
  EXPECT_GT(result.times.tracing, 0.0);
  EXPECT_GT(result.times.writing, 0.0);
  // The image border is background in every frame (sRGB of the linear background colour).
  const glm::vec3 background = linear_to_srgb(job.settings.shading.background) * 255.0f;
  for (int f = 0; f < 8; ++f) {
    const fs::path path = frame_path(folder, f);
    auto in = OIIO::ImageInput::open(path.string());
    ASSERT_TRUE(in) << path;
    std::vector<unsigned char> rgb(64 * 48 * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, rgb.data()));
    int character_pixels = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        const unsigned char* p = &rgb[(y * 64 + x) * 3];
        const bool is_background = std::abs(p[0] - background.x) <= 1.0f &&
                                   std::abs(p[1] - background.y) <= 1.0f &&
                                   std::abs(p[2] - background.z) <= 1.0f;
        if (x == 0 || y == 0 || x == 63 || y == 47) {
          EXPECT_TRUE(is_background) << "frame " << f << " pixel " << x << "," << y;
        }
        character_pixels += !is_background;
      }
    EXPECT_GT(character_pixels, 64 * 48 / 40) << "frame " << f;  // and the arm is there
  }
}

TEST(TurntableSummary, SecondsPerFrameSplitByStage) {
  const FrameTimes times{.posing = 0.2, .bvh = 0.1, .tracing = 1.5, .writing = 0.2};
  EXPECT_EQ(turntable_summary(20, 4, times, 2.4),
            "rendered 20 frames (4 already complete, skipped) in 2.40 s: 0.120 s/frame "
            "(posing 0.010, BVH 0.005, tracing 0.075, writing 0.010)");
}

TEST(TurntableProgress, ShowsFrameElapsedAndTimeLeftOnOneLine) {
  const fs::path folder = test_folder();
  const fs::path log = folder / "stderr.txt";
  std::fflush(stderr);
  const int saved = ::dup(2);
  FILE* file = std::fopen(log.c_str(), "w");
  ::dup2(::fileno(file), 2);
  {
    TurntableProgress progress(3, true);
    progress.frame_done();
    progress.frame_done();
    progress.finish();
    TurntableProgress silent(3, false);
    silent.frame_done();
    silent.finish();
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::fclose(file);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\rframe 1 of 3, "), std::string::npos) << text;
  EXPECT_NE(text.find("\rframe 2 of 3, "), std::string::npos) << text;
  EXPECT_NE(text.find(" s elapsed, about "), std::string::npos) << text;
  EXPECT_NE(text.find(" s left"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');                              // finish() ends the line
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 2);  // the silent one printed nothing
}

// Three distinct solid-colour PNG frames.
std::vector<fs::path> write_solid_frames(const fs::path& folder, int count, int width, int height) {
  fs::create_directories(folder);
  std::vector<fs::path> paths;
  for (int f = 0; f < count; ++f) {
    const fs::path path = frame_path(folder, f);
    auto out = OIIO::ImageOutput::create(path.string());
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * height * 3);
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = (i % 3 == 0) ? 80 * f : 40;
    EXPECT_TRUE(out->open(path.string(), spec));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
    out->close();
    paths.push_back(path);
  }
  return paths;
}

TEST(WriteGif, HasOneSubimagePerFrameAtTheFrameRate) {
  const fs::path folder = test_folder();
  const std::vector<fs::path> frames = write_solid_frames(folder, 3, 64, 48);
  const fs::path gif = folder / "turn.gif";
  write_gif(frames, gif, 25.0);
  auto in = OIIO::ImageInput::open(gif.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  int subimages = 0;
  while (in->seek_subimage(subimages, 0)) {
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.width, 64);
    EXPECT_EQ(spec.height, 48);
    const int* fps =
        static_cast<const int*>(spec.find_attribute("FramesPerSecond", OIIO::TypeRational)->data());
    EXPECT_EQ(fps[0], 100);
    EXPECT_EQ(fps[1], 4);  // 4/100 s per frame
    std::vector<unsigned char> pixels(static_cast<std::size_t>(64) * 48 * spec.nchannels);
    ASSERT_TRUE(
        in->read_image(subimages, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data()));
    EXPECT_NEAR(pixels[0], 80 * subimages, 2) << "frame " << subimages;
    EXPECT_NEAR(pixels[1], 40, 2);
    ++subimages;
  }
  EXPECT_EQ(subimages, 3);
}

TEST(WriteGif, MissingFrameIsAnErrorAndLeavesNoGif) {
  const fs::path folder = test_folder();
  std::vector<fs::path> frames = write_solid_frames(folder, 2, 16, 16);
  frames.push_back(frame_path(folder, 2));
  const fs::path gif = folder / "turn.gif";
  try {
    write_gif(frames, gif, 10.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_0002.png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(gif));
  for (const auto& entry : fs::directory_iterator(folder))
    EXPECT_EQ(entry.path().extension(), ".png") << "left behind: " << entry.path();
}

TEST(WriteGif, FramesOfDifferentSizesAreAnError) {
  const fs::path folder = test_folder();
  std::vector<fs::path> frames = write_solid_frames(folder / "a", 2, 16, 16);
  const std::vector<fs::path> other = write_solid_frames(folder / "b", 1, 20, 16);
  frames.push_back(other[0]);
  try {
    write_gif(frames, folder / "turn.gif", 10.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is 20x16 but"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(folder / "turn.gif"));
}

TEST(FindOnPath, FindsExecutablesOnly) {
  const fs::path folder = test_folder();
  fs::create_directories(folder / "a");
  fs::create_directories(folder / "b");
  std::ofstream(folder / "a" / "tool") << "not executable";
  std::ofstream(folder / "b" / "tool") << "#!/bin/sh\n";
  fs::permissions(folder / "b" / "tool", fs::perms::owner_all);
  const std::string path = (folder / "a").string() + ":" + (folder / "b").string();
  EXPECT_EQ(find_on_path("tool", path.c_str()), folder / "b" / "tool");
  EXPECT_EQ(find_on_path("ffmpeg", path.c_str()), std::nullopt);
  EXPECT_EQ(find_on_path("tool", nullptr), std::nullopt);
}

TEST(WriteMp4, RunsFfmpegOnTheFramePatternAndRenamesItsOutput) {
  const fs::path folder = test_folder();
  // A stand-in ffmpeg that records its arguments and writes its last one (the output file).
  const fs::path fake = folder / "ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\necho \"$@\" > \"" << (folder / "args.txt").string()
                      << "\"\nfor a; do last=$a; done\necho movie > \"$last\"\n";
  fs::permissions(fake, fs::perms::owner_all);
  const fs::path mp4 = folder / "turn.mp4";
  write_mp4(fake, folder, 12, 24.0, mp4);
  std::ifstream movie(mp4);
  std::string content;
  movie >> content;
  EXPECT_EQ(content, "movie");
  std::ifstream args_file(folder / "args.txt");
  std::string args;
  std::getline(args_file, args);
  EXPECT_NE(args.find("-framerate 24 -start_number 0 -i " + (folder / "frame_%04d.png").string() +
                      " -frames:v 12"),
            std::string::npos)
      << args;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(folder)) (void)entry, ++files;
  EXPECT_EQ(files, 3);  // ffmpeg, args.txt, turn.mp4: no temporary left
}

TEST(WriteMp4, FailingFfmpegIsAnErrorAndLeavesNoFile) {
  const fs::path folder = test_folder();
  const fs::path fake = folder / "ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\nfor a; do last=$a; done\necho half > \"$last\"\nexit 3\n";
  fs::permissions(fake, fs::perms::owner_all);
  const fs::path mp4 = folder / "turn.mp4";
  try {
    write_mp4(fake, folder, 2, 24.0, mp4);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exit status 3"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(mp4));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(folder)) (void)entry, ++files;
  EXPECT_EQ(files, 1);  // only the fake ffmpeg
}

// --- The command line, end to end (small frames: 64x48, 1 sample) ----------------------

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs `skinray turntable ARGS` with `env` prepended (e.g. "PATH=/x").
CliRun turntable(const std::string& args, const std::string& env = "") {
  const std::string command =
      env + (env.empty() ? "" : " ") + SKINRAY_CLI + " turntable " + args + " 2>&1";
  CliRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return run;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) run.output.append(buffer, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

const std::string kSmall = "--size 64x48 --spp 1 ";

// Frame file names in `folder`, sorted; hidden temporaries excluded.
std::vector<std::string> frame_files(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("frame_", 0) == 0) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> names_of(const std::vector<int>& frames) {
  std::vector<std::string> names;
  for (int f : frames) names.push_back(frame_file_name(f));
  return names;
}

// The whole file as 8-bit RGB, or empty when it cannot be read completely.
std::vector<unsigned char> read_rgb(const fs::path& path, int* width = nullptr,
                                    int* height = nullptr) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<unsigned char> pixels(static_cast<std::size_t>(spec.width) * spec.height * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, pixels.data())) return {};
  if (width) *width = spec.width;
  if (height) *height = spec.height;
  return pixels;
}

TEST(TurntableCli, FramesRendersEveryFrameAtTheSize) {
  const fs::path folder = test_folder();
  const CliRun run = turntable(kSmall + "--frames 6 -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(frame_files(folder), names_of(iota(0, 5)));
  for (int f = 0; f < 6; ++f) {
    int width = 0, height = 0;
    EXPECT_FALSE(read_rgb(frame_path(folder, f), &width, &height).empty());
    EXPECT_EQ(width, 64);
    EXPECT_EQ(height, 48);
  }
  EXPECT_NE(run.output.find("rendered 6 frames (0 already complete, skipped)"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("posing"), std::string::npos);
  EXPECT_NE(run.output.find("BVH"), std::string::npos);
  EXPECT_NE(run.output.find("tracing"), std::string::npos);
  // stderr is not a terminal here: no progress line.
  EXPECT_EQ(run.output.find("frame 1 of"), std::string::npos) << run.output;
}

TEST(TurntableCli, RangeAndShardRenderTheirFramesOnly) {
  const fs::path folder = test_folder();
  CliRun run = turntable(kSmall + "--frames 12 --range 2-4 -o " + (folder / "range").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(frame_files(folder / "range"), names_of({2, 3, 4}));
  run = turntable(kSmall + "--frames 7 --shard 1/3 -o " + (folder / "shard").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(frame_files(folder / "shard"), names_of({1, 4}));
  run = turntable(kSmall + "--frames 12 --range 3-10 --shard 0/4 -o " + (folder / "both").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(frame_files(folder / "both"), names_of({4, 8}));
}

TEST(TurntableCli, ShardsTogetherMakeTheSameFramesAsOneRun) {
  const fs::path folder = test_folder();
  ASSERT_EQ(turntable(kSmall + "--frames 5 -o " + (folder / "one").string()).exit_code, 0);
  for (const char* shard : {"0/2", "1/2"})
    ASSERT_EQ(
        turntable(kSmall + "--frames 5 --shard " + shard + " -o " + (folder / "split").string())
            .exit_code,
        0);
  // Each shard frames the camera on the whole animation, and a refitted scene traces as a
  // fresh one: the frames are the same to the bit.
  for (int f = 0; f < 5; ++f)
    EXPECT_EQ(read_rgb(frame_path(folder / "one", f)), read_rgb(frame_path(folder / "split", f)))
        << "frame " << f;
}

TEST(TurntableCli, ARerunRendersNothingNewAndFillsOnlyTheGaps) {
  const fs::path folder = test_folder();
  ASSERT_EQ(turntable(kSmall + "--frames 5 -o " + folder.string()).exit_code, 0);
  std::vector<fs::file_time_type> written;
  for (int f = 0; f < 5; ++f) written.push_back(fs::last_write_time(frame_path(folder, f)));
  CliRun run = turntable(kSmall + "--frames 5 -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("rendered 0 frames (5 already complete, skipped)"), std::string::npos)
      << run.output;
  for (int f = 0; f < 5; ++f) EXPECT_EQ(fs::last_write_time(frame_path(folder, f)), written[f]);

  fs::remove(frame_path(folder, 3));
  run = turntable(kSmall + "--frames 5 -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("rendered 1 frame (4 already complete, skipped)"), std::string::npos)
      << run.output;
  EXPECT_TRUE(fs::exists(frame_path(folder, 3)));
  for (int f : {0, 1, 2, 4}) EXPECT_EQ(fs::last_write_time(frame_path(folder, f)), written[f]);
}

TEST(TurntableCli, AKilledRunLeavesOnlyCompleteFrames) {
  const fs::path folder = test_folder();
  // Big enough frames that the kill lands while frames are being written.
  const std::string size = "--size 320x240";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execl(SKINRAY_CLI, SKINRAY_CLI, "turntable", "--size", "320x240", "--spp", "4", "--frames",
            "400", "-o", folder.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it as soon as a few frames are there.
  for (int wait = 0; wait < 2000 && frame_files(folder).size() < 3; ++wait) ::usleep(5000);
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  const std::vector<std::string> frames = frame_files(folder);
  ASSERT_GE(frames.size(), 3u);
  EXPECT_LT(frames.size(), 400u);
  for (const std::string& name : frames) {
    int width = 0, height = 0;
    EXPECT_FALSE(read_rgb(folder / name, &width, &height).empty()) << name << " is incomplete";
    EXPECT_EQ(width, 320) << name;
    EXPECT_EQ(height, 240) << name;
  }
  // Frames are written in order: the complete ones are exactly the first few.
  EXPECT_EQ(frames, names_of(iota(0, static_cast<int>(frames.size()) - 1)));
}

TEST(TurntableCli, GifHasOneSubimagePerFrame) {
  const fs::path folder = test_folder();
  const fs::path gif = folder / "turn.gif";
  const CliRun run = turntable(kSmall + "--frames 5 --fps 20 --gif " + gif.string() + " -o " +
                               (folder / "frames").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  auto in = OIIO::ImageInput::open(gif.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  int subimages = 0;
  while (in->seek_subimage(subimages, 0)) {
    EXPECT_EQ(in->spec().width, 64);
    EXPECT_EQ(in->spec().height, 48);
    ++subimages;
  }
  EXPECT_EQ(subimages, 5);
  in->seek_subimage(0, 0);
  const int* fps = static_cast<const int*>(
      in->spec().find_attribute("FramesPerSecond", OIIO::TypeRational)->data());
  EXPECT_EQ(fps[1], 5);  // 5/100 s per frame
}

TEST(TurntableCli, GifOfAnIncompleteShardIsAnError) {
  const fs::path folder = test_folder();
  const fs::path gif = folder / "turn.gif";
  const CliRun run = turntable(kSmall + "--frames 4 --shard 0/2 --gif " + gif.string() + " -o " +
                               (folder / "frames").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("frames 1, 3 are not rendered yet"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(gif));
  EXPECT_EQ(frame_files(folder / "frames"), names_of({0, 2}));  // the shard itself is done
}

TEST(TurntableCli, Mp4WithoutFfmpegSaysSoPlainlyBeforeRendering) {
  const fs::path folder = test_folder();
  fs::create_directories(folder / "empty-path");
  const CliRun run = turntable(kSmall + "--frames 3 --mp4 " + (folder / "turn.mp4").string() +
                                   " -o " + (folder / "frames").string(),
                               "PATH=" + (folder / "empty-path").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("ffmpeg is not on PATH, so no MP4 can be made"), std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(folder / "turn.mp4"));
  EXPECT_FALSE(fs::exists(folder / "frames"));  // no work done
}

TEST(TurntableCli, Mp4RunsFfmpegFromPath) {
  const fs::path folder = test_folder();
  fs::create_directories(folder / "bin");
  const fs::path fake = folder / "bin" / "ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\nfor a; do last=$a; done\necho movie > \"$last\"\n";
  fs::permissions(fake, fs::perms::owner_all);
  const CliRun run = turntable(kSmall + "--frames 3 --mp4 " + (folder / "turn.mp4").string() +
                                   " -o " + (folder / "frames").string(),
                               "PATH=" + (folder / "bin").string() + ":/usr/bin:/bin");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(folder / "turn.mp4"));
  EXPECT_NE(run.output.find("ffmpeg " + fake.string()), std::string::npos) << run.output;
}

TEST(TurntableCli, HeldPoseWithoutOrbitGivesIdenticalFrames) {
  const fs::path folder = test_folder();
  CliRun run =
      turntable(kSmall + "--frames 3 --orbit 0 --time 0.5 -o " + (folder / "held").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(read_rgb(frame_path(folder / "held", 0)), read_rgb(frame_path(folder / "held", 2)));
  // Without --time the animation plays: the frames differ even with the camera still.
  run = turntable(kSmall + "--frames 3 --orbit 0 -o " + (folder / "playing").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(read_rgb(frame_path(folder / "playing", 0)),
            read_rgb(frame_path(folder / "playing", 1)));
  // With --time but orbiting: the view turns.
  run = turntable(kSmall + "--frames 4 --time 0.5 -o " + (folder / "orbit").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(read_rgb(frame_path(folder / "orbit", 0)), read_rgb(frame_path(folder / "orbit", 1)));
}

TEST(TurntableCli, CompareFramesAreTheLayout) {
  const fs::path folder = test_folder();
  const CliRun run = turntable(kSmall + "--frames 2 --compare -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  int width = 0, height = 0;
  EXPECT_FALSE(read_rgb(frame_path(folder, 1), &width, &height).empty());
  EXPECT_GT(width, 5 * 64);  // five panels side by side, with captions below
  EXPECT_GT(height, 48);
}

TEST(TurntableCli, BadInputExitsTwoNamingTheProblem) {
  const fs::path folder = test_folder();
  CliRun run = turntable(kSmall + "--frames 8 --range 5-9 -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--range 5-9: frame 9 is past the last frame 7"), std::string::npos)
      << run.output;
  run = turntable(kSmall + "--shard 2/2 -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--shard 2/2: K must be below N"), std::string::npos) << run.output;
  run = turntable(kSmall + "--method nope -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--method nope: unknown method"), std::string::npos) << run.output;
  run = turntable(kSmall + "--compare --method eq2 -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  // CLI::Range lets NaN through; a NaN camera made Embree abort (exit 134).
  for (const char* option : {"--azimuth nan ", "--elevation nan ", "--fov nan ", "--orbit inf "}) {
    run = turntable(kSmall + option + "-o " + folder.string());
    EXPECT_EQ(run.exit_code, 2) << option << run.output;
    EXPECT_NE(run.output.find("must be a finite number"), std::string::npos) << run.output;
  }
  EXPECT_TRUE(frame_files(folder).empty());
}

}  // namespace
}  // namespace skinray
