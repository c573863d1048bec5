// Turntable frame scheduling, naming, resuming, interrupted writes, GIF and MP4 assembly.
#include "renderer/turntable/turntable.h"
#include "renderer/images/palette_dither.h"
#include "renderer/images/video_output.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gif_lib.h>
#include <gtest/gtest.h>

#include "renderer/images/image_output.h"
#include "renderer/tracing/embree_device.h"
#include "scenes/atomic_file.h"
#include "scenes/builtin_characters.h"
#include "skinning/base/input_error.h"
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
  const TurntableMotion motion{
      .frame_count = 8, .end_time = 2.5, .azimuth0_deg = 30.0f, .orbit_deg = 360.0f};
  EXPECT_DOUBLE_EQ(motion.time(0), 0.0);  // a glTF clip starts at 0, whatever its first key
  EXPECT_DOUBLE_EQ(motion.time(4), 1.25);
  EXPECT_DOUBLE_EQ(motion.time(7), 2.5 * 7 / 8);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(0), 30.0f);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(2), 120.0f);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(7), 30.0f + 315.0f);
}

TEST(TurntableMotion, TheClipPlaysFromZeroWhateverItsFirstKey) {
  // glTF: a clip whose keys run from 0.5 to 2 s is the clip [0, 2], its first pose held first.
  LoadedCharacter loaded;
  loaded.character = make_builtin_character("arm", 8);
  loaded.animation = 0;
  AnimationChannel& channel = loaded.character.animations[0].channels.at(0);
  channel.times = {0.5f, 2.0f};
  channel.values.resize(2);
  const TurntableMotion motion = turntable_motion(loaded, false, 4, 0.0f, 360.0f);
  EXPECT_EQ(motion.time(0), 0.0);
  EXPECT_EQ(motion.time(2), 1.0);
  EXPECT_EQ(motion.time(3), 1.5);
  // One key, at 0: a pose, every frame at 0 (and the camera still turns).
  channel.times = {0.0f};
  channel.values.resize(1);
  const TurntableMotion pose = turntable_motion(loaded, false, 4, 0.0f, 360.0f);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(pose.time(k), 0.0);
  EXPECT_FLOAT_EQ(pose.azimuth_deg(1), 90.0f);
}

TEST(TurntableMotion, HoldTimeFreezesThePose) {
  TurntableMotion motion{.frame_count = 4, .end_time = 2.0, .hold_time = 0.75};
  motion.orbit_deg = 90.0f;
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(motion.time(k), 0.75);
  EXPECT_FLOAT_EQ(motion.azimuth_deg(3), 30.0f + 67.5f);
}

TEST(TurntableViews, SameDistanceEveryFrameAndTheBoxAlwaysInside) {
  const Bounds box{{-1.0f, 0.0f, -0.3f}, {1.0f, 2.5f, 0.3f}};  // wide and flat: framing varies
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
  const Bounds box = animation_bounds(prepared, 0, times);
  glm::vec3 lo(1e30f), hi(-1e30f);
  // Every time relative to the first time's frame origin.
  const glm::dvec3 origin = sample_frame_pose(arm, 0, times[0]).origin;
  EXPECT_EQ(turntable_origin(prepared, 0, times[0], SkinningModel::kLinearBlend), origin);
  for (double t : times) {
    const PosedCharacter posed = pose_character(
        prepared, sample_frame_pose(arm, 0, t, SkinningModel::kLinearBlend, origin), {});
    EXPECT_EQ(posed.origin, origin);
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
  const Bounds rest = animation_bounds(prepared, 0, std::vector<double>{0.0});
  EXPECT_GT(glm::length(box.hi - box.lo), glm::length(rest.hi - rest.lo) * 1.01f);
}

// Eight frames of the built-in arm's animation, 64x48 at one sample, into `folder`.
TurntableJob small_arm_job(const PreparedCharacter& prepared, const fs::path& folder) {
  TurntableJob job;
  job.prepared = &prepared;
  job.animation = 0;
  job.motion = {.frame_count = 8, .end_time = prepared.character->animations[0].end_time()};
  job.settings.width = 64, job.settings.height = 48, job.settings.spp = 1;
  job.folder = folder;
  job.frames = {0, 1, 2, 3, 4, 5, 6, 7};
  return job;
}

// A whole file's bytes ("" when it is missing).
std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(RenderTurntable, NothingLeavesTheImageAndEveryFrameIsRendered) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const fs::path folder = test_folder();
  TurntableJob job = small_arm_job(prepared, folder);
  const EmbreeDevice device;
  std::vector<int> written;
  job.on_frame_written = [&written](int frame) { written.push_back(frame); };
  const TurntableResult result = render_turntable(device, job);
  EXPECT_EQ(result.rendered, 8);
  EXPECT_EQ(written, job.frames) << "each frame is reported once complete, in order";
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

// Frames kept waiting for the writer are the same files, written and reported in order, as
// frames written one by one. The large budget runs first: in a process of its own (CTest), its
// first frames then wait while the image module loads.
TEST(RenderTurntable, FramesThatWaitForTheWriterAreWrittenInOrderAndUnchanged) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const EmbreeDevice device;
  const fs::path folder = test_folder();
  std::vector<std::string> batched;
  for (const std::size_t budget : {std::size_t{1} << 30, std::size_t{0}}) {
    const fs::path out = folder / std::to_string(budget);
    fs::create_directories(out);
    TurntableJob job = small_arm_job(prepared, out);
    job.max_unwritten_bytes = budget;
    std::vector<int> written;
    job.on_frame_written = [&](int frame) {
      EXPECT_TRUE(fs::is_regular_file(frame_path(out, frame))) << "reported before complete";
      written.push_back(frame);
    };
    EXPECT_EQ(render_turntable(device, job).rendered, 8);
    EXPECT_EQ(written, job.frames) << "budget " << budget;
    for (int f = 0; f < 8; ++f) {
      const std::string bytes = file_bytes(frame_path(out, f));
      ASSERT_FALSE(bytes.empty());
      if (budget != 0)
        batched.push_back(bytes);
      else
        EXPECT_EQ(bytes, batched[f]) << "frame " << f;
    }
  }
}

// A frame that cannot be written ends the turntable with its error; the frames before it are
// complete and reported, none after it is written.
TEST(RenderTurntable, AWriteErrorReportsTheFramesBeforeItAndWritesNoneAfter) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const EmbreeDevice device;
  const fs::path folder = test_folder();
  fs::create_directory(frame_path(folder, 3));  // a folder where frame 3's file belongs
  TurntableJob job = small_arm_job(prepared, folder);
  std::vector<int> written;
  job.on_frame_written = [&written](int frame) { written.push_back(frame); };
  EXPECT_THROW(render_turntable(device, job), InputError);
  EXPECT_EQ(written, (std::vector<int>{0, 1, 2}));
  for (int f = 0; f < 8; ++f)
    EXPECT_EQ(fs::is_regular_file(frame_path(folder, f)), f < 3) << "frame " << f;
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

// Each frame gets its own 256-colour palette (median cut over 5 bits per channel): shading ramps
// of two hues (fewer than 256 colours, like a render's) keep their colours within the 5-bit
// step, and the GIF loops forever.
TEST(WriteGif, AGradientKeepsItsColoursAndTheGifLoops) {
  const fs::path folder = test_folder();
  const int width = 96, height = 64;
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      unsigned char* p = &pixels[(static_cast<std::size_t>(y) * width + x) * 3];
      const int level = 255 * x / (width - 1);
      p[0] = static_cast<unsigned char>(level);
      p[1] = static_cast<unsigned char>(y < height / 2 ? level : level / 2);
      p[2] = static_cast<unsigned char>(y < height / 2 ? level : 40);
    }
  const fs::path frame = folder / "frame_0000.png";
  {
    auto out = OIIO::ImageOutput::create(frame.string());
    ASSERT_TRUE(out);
    ASSERT_TRUE(
        out->open(frame.string(), OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
    out->close();
  }
  const fs::path gif = folder / "gradient.gif";
  write_gif(std::vector<fs::path>{frame}, gif, 10.0);
  auto in = OIIO::ImageInput::open(gif.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_EQ(in->spec().get_int_attribute("gif:LoopCount", -1), 0) << "0: loop forever";
  std::vector<unsigned char> read(static_cast<std::size_t>(width) * height * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, read.data()));
  double total = 0.0;
  int worst = 0;
  for (std::size_t i = 0; i < read.size(); ++i) {
    const int difference = std::abs(int(read[i]) - int(pixels[i]));
    total += difference;
    worst = std::max(worst, difference);
  }
  EXPECT_LT(total / read.size(), 3.0);
  EXPECT_LE(worst, 8);
}

// An interleaved 8-bit RGB image as one PNG frame.
fs::path write_rgb_frame(const fs::path& path, int width, int height,
                         const std::vector<unsigned char>& pixels) {
  auto out = OIIO::ImageOutput::create(path.string());
  EXPECT_TRUE(out);
  EXPECT_TRUE(out->open(path.string(), OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8)));
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  out->close();
  return path;
}

std::vector<unsigned char> read_gif_frame(const fs::path& gif, int width, int height) {
  auto in = OIIO::ImageInput::open(gif.string());
  EXPECT_TRUE(in) << OIIO::geterror();
  std::vector<unsigned char> read(static_cast<std::size_t>(width) * height * 3);
  if (in) {
    EXPECT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, read.data()));
  }
  return read;
}

// The largest and the mean difference, over 8x8 blocks and channels, of two images' block means,
// over the blocks at least `margin` pixels from the image's edges.
struct BlockError {
  double max = 0.0, mean = 0.0;
};
BlockError block_mean_error(const std::vector<unsigned char>& a, const std::vector<double>& b,
                            int width, int height, int margin) {
  constexpr int kBlock = 8;
  BlockError error;
  int blocks = 0;
  for (int by = margin; by + kBlock <= height - margin; by += kBlock)
    for (int bx = margin; bx + kBlock <= width - margin; bx += kBlock)
      for (int k = 0; k < 3; ++k) {
        double sum_a = 0.0, sum_b = 0.0;
        for (int y = by; y < by + kBlock; ++y)
          for (int x = bx; x < bx + kBlock; ++x) {
            const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3 + k;
            sum_a += a[i], sum_b += b[i];
          }
        const double difference = std::abs(sum_a - sum_b) / (kBlock * kBlock);
        error.max = std::max(error.max, difference);
        error.mean += difference;
        ++blocks;
      }
  error.mean /= blocks;
  return error;
}

// Smooth shading does not band: a two-way gradient (red along x, green along y, more colours
// than a palette holds) written as a GIF and decoded keeps its 8x8 block means within about one
// 8-bit level, where giflib's own indices (each pixel the entry of its 5-bit cell, what the
// writer did before dithering) are off by several. At the gradient's ends no palette reaches
// the source (an entry is the mean of a box of colours, up to half a box inside it, and a box is
// up to about 24 levels wide here), so the blocks compared are those 24 pixels (16 levels of
// red, 22 of green) or more from the edges.
TEST(WriteGif, AGradientIsDitheredSoThatBlockMeansFollowTheSource) {
  const fs::path folder = test_folder();
  const int width = 320, height = 160, kMargin = 24;
  std::vector<double> exact(static_cast<std::size_t>(width) * height * 3);
  std::vector<unsigned char> pixels(exact.size());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
      const int levels[3] = {16 + 208 * x / (width - 1), 40 + 150 * y / (height - 1), 96};
      for (int k = 0; k < 3; ++k) pixels[i + k] = static_cast<unsigned char>(levels[k]);
    }
  for (std::size_t i = 0; i < exact.size(); ++i) exact[i] = pixels[i];
  const fs::path frame = write_rgb_frame(folder / "frame_0000.png", width, height, pixels);
  write_gif(std::vector<fs::path>{frame}, folder / "gradient.gif", 10.0);
  const BlockError dithered = block_mean_error(
      read_gif_frame(folder / "gradient.gif", width, height), exact, width, height, kMargin);

  // The undithered reference: giflib's palette and its own nearest-cell indices.
  const std::size_t count = static_cast<std::size_t>(width) * height;
  std::vector<GifByteType> r(count), g(count), b(count), indices(count);
  for (std::size_t p = 0; p < count; ++p)
    r[p] = pixels[3 * p], g[p] = pixels[3 * p + 1], b[p] = pixels[3 * p + 2];
  int colours = 256;
  std::array<GifColorType, 256> palette{};
  ASSERT_EQ(GifQuantizeBuffer(width, height, &colours, r.data(), g.data(), b.data(), indices.data(),
                              palette.data()),
            GIF_OK);
  std::vector<unsigned char> banded(exact.size());
  for (std::size_t p = 0; p < count; ++p) {
    const GifColorType& c = palette[indices[p]];
    banded[3 * p] = c.Red, banded[3 * p + 1] = c.Green, banded[3 * p + 2] = c.Blue;
  }
  const BlockError undithered = block_mean_error(banded, exact, width, height, kMargin);
  std::printf(
      "8x8 block means vs the source: dithered max %.2f mean %.3f, undithered max %.2f "
      "mean %.3f (levels)\n",
      dithered.max, dithered.mean, undithered.max, undithered.mean);
  EXPECT_LT(dithered.max, 1.5);
  EXPECT_LT(dithered.mean, 0.5);
  EXPECT_GT(undithered.max, 4.0);
  EXPECT_GT(undithered.mean, 5.0 * dithered.mean);
}

// What a turntable's background needs: a flat colour off giflib's 8-code grid is decoded as
// itself in every pixel (its entry is its pixels' mean, so there is no error to diffuse and no
// speckle), while a gradient beside it is still dithered.
TEST(WriteGif, AFlatBackgroundKeepsItsExactColourBesideAGradient) {
  const fs::path folder = test_folder();
  const int width = 128, height = 64;
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * height * 3);
  const unsigned char background[3] = {49, 51, 57};  // render_settings.h's, encoded
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      unsigned char* p = &pixels[(static_cast<std::size_t>(y) * width + x) * 3];
      const bool figure = x >= 40 && x < 100 && y >= 8 && y < 56;
      for (int k = 0; k < 3; ++k)
        p[k] = figure ? static_cast<unsigned char>(60 + 2 * (x - 40) + 30 * k) : background[k];
    }
  const fs::path frame = write_rgb_frame(folder / "frame_0000.png", width, height, pixels);
  write_gif(std::vector<fs::path>{frame}, folder / "flat.gif", 10.0);
  const std::vector<unsigned char> read = read_gif_frame(folder / "flat.gif", width, height);
  int changed = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const bool figure = x >= 40 && x < 100 && y >= 8 && y < 56;
      const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
      if (!figure)
        for (int k = 0; k < 3; ++k) changed += read[i + k] != background[k];
    }
  EXPECT_EQ(changed, 0) << "background channels decoded to another code";
}

// The nearest-entry lookup (16^3 cells, each with its candidates) against a search of every
// entry, on palettes with ties (repeated entries), few entries and 256, over random colours
// and a grid through every cell.
TEST(NearestPaletteIndexTest, AgreesWithBruteForceIncludingTies) {
  std::mt19937 random(28);
  std::uniform_int_distribution<int> code(0, 255);
  const auto brute_force = [](std::span<const Rgb8> palette, Rgb8 c) {
    int best = 0, best_distance = 1 << 30;
    for (std::size_t i = 0; i < palette.size(); ++i) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d += (palette[i][k] - c[k]) * (palette[i][k] - c[k]);
      if (d < best_distance) best = int(i), best_distance = d;
    }
    return best;
  };
  for (const int size : {1, 3, 17, 256}) {
    std::vector<Rgb8> palette(size);
    for (Rgb8& entry : palette)
      for (auto& c : entry) c = static_cast<uint8_t>(code(random));
    if (size >= 17) palette[9] = palette[4];  // a repeated entry: the lower index wins
    if (size == 256)  // and entries on a grid, as giflib's are: equidistant colours tie
      for (int i = 0; i < 64; ++i) palette[i] = {uint8_t(64 * (i % 4)), uint8_t(8 * (i / 4)), 128};
    NearestPaletteIndex nearest(palette);
    for (int i = 0; i < 100000; ++i) {
      const Rgb8 c = {uint8_t(code(random)), uint8_t(code(random)), uint8_t(code(random))};
      ASSERT_EQ(nearest(c), brute_force(palette, c)) << "palette of " << size;
    }
    for (int r = 0; r < 256; r += 5)
      for (int g = 0; g < 256; g += 5)
        for (int b = 0; b < 256; b += 5) {
          const Rgb8 c = {uint8_t(r), uint8_t(g), uint8_t(b)};
          ASSERT_EQ(nearest(c), brute_force(palette, c)) << "palette of " << size;
        }
  }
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

}  // namespace
}  // namespace skinray
