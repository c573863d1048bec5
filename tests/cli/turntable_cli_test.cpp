// `skinray turntable` end to end, as a user runs it (small frames: 64x48, 1 sample).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "renderer/turntable/turntable.h"
#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

std::vector<int> iota(int first, int last) {
  std::vector<int> v;
  for (int i = first; i <= last; ++i) v.push_back(i);
  return v;
}

// Runs `skinray turntable ARGS`, with `env` ("PATH=/x") set for it.
CliRun turntable(const std::string& args, const std::string& env = "") {
  CliOptions options;
  if (!env.empty()) options.environment.push_back(env);
  return run_skinray("turntable " + args, options);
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
  const fs::path folder = fresh_test_folder();
  const CliRun run = turntable(kSmall + "--frames 6 -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(frame_files(folder), names_of(iota(0, 5)));
  for (int f = 0; f < 6; ++f) {
    int width = 0, height = 0;
    EXPECT_FALSE(read_rgb(frame_path(folder, f), &width, &height).empty());
    EXPECT_EQ(width, 64);
    EXPECT_EQ(height, 48);
  }
  EXPECT_NE(run.all().find("rendered 6 frames (0 already complete, skipped)"), std::string::npos)
      << run.all();
  EXPECT_NE(run.all().find("posing"), std::string::npos);
  EXPECT_NE(run.all().find("BVH"), std::string::npos);
  EXPECT_NE(run.all().find("tracing"), std::string::npos);
  // stderr is not a terminal here: no progress line.
  EXPECT_EQ(run.all().find("frame 1 of"), std::string::npos) << run.all();
}

TEST(TurntableCli, RangeAndShardRenderTheirFramesOnly) {
  const fs::path folder = fresh_test_folder();
  CliRun run = turntable(kSmall + "--frames 12 --range 2-4 -o " + (folder / "range").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(frame_files(folder / "range"), names_of({2, 3, 4}));
  run = turntable(kSmall + "--frames 7 --shard 1/3 -o " + (folder / "shard").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(frame_files(folder / "shard"), names_of({1, 4}));
  run = turntable(kSmall + "--frames 12 --range 3-10 --shard 0/4 -o " + (folder / "both").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(frame_files(folder / "both"), names_of({4, 8}));
}

TEST(TurntableCli, ShardsTogetherMakeTheSameFramesAsOneRun) {
  const fs::path folder = fresh_test_folder();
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

// The line the run prints about its automatic choices ("panels WxH (automatic), error scale
// ..."), or empty.
std::string automatic_line(const CliRun& run) {
  const std::size_t start = run.out.find("panels ");
  return start == std::string::npos ? std::string()
                                    : run.out.substr(start, run.out.find('\n', start) - start);
}

TEST(TurntableCli, ShardsAgreeWithOneRunUnderAutomaticSizeAndScale) {
  const fs::path folder = fresh_test_folder();
  const std::string common = "--resolution 16 --spp 1 --frames 4 --compare ";
  const CliRun one = turntable(common + "-o " + (folder / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.all();
  const std::string choices = automatic_line(one);
  EXPECT_NE(choices.find("(automatic), error scale 0 to "), std::string::npos) << one.all();
  EXPECT_NE(choices.find("deg (automatic)"), std::string::npos) << one.all();
  for (const char* shard : {"0/2", "1/2"}) {
    const CliRun part =
        turntable(common + "--shard " + shard + " -o " + (folder / "split").string());
    ASSERT_EQ(part.exit_code, 0) << part.all();
    EXPECT_EQ(automatic_line(part), choices) << "shard " << shard;
  }
  const CliRun range = turntable(common + "--range 3-3 -o " + (folder / "range").string());
  ASSERT_EQ(range.exit_code, 0) << range.all();
  EXPECT_EQ(automatic_line(range), choices);
  // The same panel size and error scale in every run, hence the same frames to the bit.
  int width = 0, height = 0;
  for (int f = 0; f < 4; ++f) {
    const std::vector<unsigned char> full =
        read_rgb(frame_path(folder / "one", f), &width, &height);
    ASSERT_FALSE(full.empty());
    EXPECT_EQ(full, read_rgb(frame_path(folder / "split", f))) << "frame " << f;
  }
  EXPECT_EQ(read_rgb(frame_path(folder / "one", 3)), read_rgb(frame_path(folder / "range", 3)));
  EXPECT_GT(width, 5 * 100);  // five automatic panels side by side, not the 64 x 48 of kSmall
}

TEST(TurntableCli, ARerunRendersNothingNewAndFillsOnlyTheGaps) {
  const fs::path folder = fresh_test_folder();
  ASSERT_EQ(turntable(kSmall + "--frames 5 -o " + folder.string()).exit_code, 0);
  std::vector<fs::file_time_type> written;
  for (int f = 0; f < 5; ++f) written.push_back(fs::last_write_time(frame_path(folder, f)));
  CliRun run = turntable(kSmall + "--frames 5 -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.all().find("rendered 0 frames (5 already complete, skipped)"), std::string::npos)
      << run.all();
  for (int f = 0; f < 5; ++f) EXPECT_EQ(fs::last_write_time(frame_path(folder, f)), written[f]);

  fs::remove(frame_path(folder, 3));
  run = turntable(kSmall + "--frames 5 -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.all().find("rendered 1 frame (4 already complete, skipped)"), std::string::npos)
      << run.all();
  EXPECT_TRUE(fs::exists(frame_path(folder, 3)));
  for (int f : {0, 1, 2, 4}) EXPECT_EQ(fs::last_write_time(frame_path(folder, f)), written[f]);
}

TEST(TurntableCli, AKilledRunLeavesOnlyCompleteFrames) {
  const fs::path folder = fresh_test_folder();
  const std::string binary = skinray_binary().string();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Big enough frames that the kill lands while frames are being written.
    ::execl(binary.c_str(), binary.c_str(), "turntable", "--size", "320x240", "--spp", "4",
            "--frames", "400", "-o", folder.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Killed as soon as the first frame is there, however long that takes on a loaded machine
  // (400 frames take far longer than the first one).
  int status = 0;
  while (frame_files(folder).empty() && ::waitpid(child, &status, WNOHANG) == 0) ::usleep(2000);
  ::kill(child, SIGKILL);
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it could be killed";
  const std::vector<std::string> frames = frame_files(folder);
  ASSERT_GE(frames.size(), 1u);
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
  const fs::path folder = fresh_test_folder();
  const fs::path gif = folder / "turn.gif";
  const CliRun run = turntable(kSmall + "--frames 5 --fps 20 --gif " + gif.string() + " -o " +
                               (folder / "frames").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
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
  const fs::path folder = fresh_test_folder();
  const fs::path gif = folder / "turn.gif";
  const CliRun run = turntable(kSmall + "--frames 4 --shard 0/2 --gif " + gif.string() + " -o " +
                               (folder / "frames").string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.all().find("frames 1, 3 are not rendered yet"), std::string::npos) << run.all();
  EXPECT_FALSE(fs::exists(gif));
  EXPECT_EQ(frame_files(folder / "frames"), names_of({0, 2}));  // the shard itself is done
}

TEST(TurntableCli, ShardAutoReadsTheArrayIndexAndAssembleBuildsTheGifAlone) {
  const fs::path folder = fresh_test_folder();
  const fs::path frames = folder / "frames", gif = folder / "turn.gif";
  for (const char* index : {"SLURM_ARRAY_TASK_ID=1", "JOB_COMPLETION_INDEX=0"}) {
    const CliRun run =
        turntable(kSmall + "--frames 5 --shard auto --shard-count 2 -o " + frames.string(), index);
    ASSERT_EQ(run.exit_code, 0) << run.all();
    EXPECT_NE(run.out.find("kernels: skinning "), std::string::npos) << run.out;
    EXPECT_NE(run.out.find(", embree "), std::string::npos) << run.out;
  }
  EXPECT_EQ(frame_files(frames), names_of(iota(0, 4)));
  EXPECT_TRUE(fs::exists(frames / "turntable.json"));
  // No model option, no --frames: the manifest gives the count; nothing is rendered.
  const CliRun run = turntable("--assemble -o " + frames.string() + " --gif " + gif.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(run.out.find("kernels:"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("(5 frames at 12 fps)"), std::string::npos) << run.out;
  auto in = OIIO::ImageInput::open(gif.string());
  ASSERT_TRUE(in);
  int subimages = 0;
  while (in->seek_subimage(subimages, 0)) ++subimages;
  EXPECT_EQ(subimages, 5);
}

TEST(TurntableCli, AssembleListsTheMissingFramesAndRefusesAnotherFrameCount) {
  const fs::path folder = fresh_test_folder();
  const fs::path frames = folder / "frames", gif = folder / "turn.gif";
  CliRun run = turntable(kSmall + "--frames 6 --shard 1/3 -o " + frames.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  run = turntable("--assemble -o " + frames.string() + " --gif " + gif.string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("frames 0, 2, 3, 5 are not rendered yet"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(gif));
  run = turntable("--assemble --frames 7 -o " + frames.string() + " --gif " + gif.string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("holds a turntable of 6 frames"), std::string::npos) << run.err;
  // A shard given another --frames would split another turntable: refused before rendering.
  run = turntable(kSmall + "--frames 8 --shard 0/3 -o " + frames.string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_EQ(frame_files(frames), names_of({1, 4}));
  run = turntable("--assemble -o " + (folder / "none").string() + " --gif " + gif.string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("no such folder of frames"), std::string::npos) << run.err;
  run = turntable("--assemble -o " + frames.string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("give --gif FILE"), std::string::npos) << run.err;
}

TEST(TurntableCli, ShardAutoWithoutAnIndexVariableNamesThem) {
  const fs::path folder = fresh_test_folder();
  const CliRun run = turntable(
      kSmall + "--frames 4 --shard auto --shard-count 2 -o " + (folder / "frames").string(),
      "SLURM_ARRAY_TASK_ID=");
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("none of SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX is set"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(fs::exists(folder / "frames"));
}

TEST(TurntableCli, Mp4WithoutFfmpegSaysSoPlainlyBeforeRendering) {
  const fs::path folder = fresh_test_folder();
  fs::create_directories(folder / "empty-path");
  const CliRun run = turntable(kSmall + "--frames 3 --mp4 " + (folder / "turn.mp4").string() +
                                   " -o " + (folder / "frames").string(),
                               "PATH=" + (folder / "empty-path").string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.all().find("ffmpeg is not on PATH, so no MP4 can be made"), std::string::npos)
      << run.all();
  EXPECT_FALSE(fs::exists(folder / "turn.mp4"));
  EXPECT_FALSE(fs::exists(folder / "frames"));  // no work done
}

TEST(TurntableCli, Mp4RunsFfmpegFromPath) {
  const fs::path folder = fresh_test_folder();
  fs::create_directories(folder / "bin");
  const fs::path fake = folder / "bin" / "ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\nfor a; do last=$a; done\necho movie > \"$last\"\n";
  fs::permissions(fake, fs::perms::owner_all);
  const CliRun run = turntable(kSmall + "--frames 3 --mp4 " + (folder / "turn.mp4").string() +
                                   " -o " + (folder / "frames").string(),
                               "PATH=" + (folder / "bin").string() + ":/usr/bin:/bin");
  EXPECT_EQ(run.exit_code, 0) << run.all();
  EXPECT_TRUE(fs::exists(folder / "turn.mp4"));
  EXPECT_NE(run.all().find("ffmpeg " + fake.string()), std::string::npos) << run.all();
}

TEST(TurntableCli, HeldPoseWithoutOrbitGivesIdenticalFrames) {
  const fs::path folder = fresh_test_folder();
  CliRun run =
      turntable(kSmall + "--frames 3 --orbit 0 --time 0.5 -o " + (folder / "held").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(read_rgb(frame_path(folder / "held", 0)), read_rgb(frame_path(folder / "held", 2)));
  // Without --time the animation plays: the frames differ even with the camera still.
  run = turntable(kSmall + "--frames 3 --orbit 0 -o " + (folder / "playing").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(read_rgb(frame_path(folder / "playing", 0)),
            read_rgb(frame_path(folder / "playing", 1)));
  // With --time but orbiting: the view turns.
  run = turntable(kSmall + "--frames 4 --time 0.5 -o " + (folder / "orbit").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(read_rgb(frame_path(folder / "orbit", 0)), read_rgb(frame_path(folder / "orbit", 1)));
}

TEST(TurntableCli, CompareFramesAreTheLayout) {
  const fs::path folder = fresh_test_folder();
  const CliRun run = turntable(kSmall + "--frames 2 --compare -o " + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  int width = 0, height = 0;
  EXPECT_FALSE(read_rgb(frame_path(folder, 1), &width, &height).empty());
  EXPECT_GT(width, 5 * 64);  // five panels side by side, with captions below
  EXPECT_GT(height, 48);
}

TEST(TurntableCli, BadInputExitsTwoNamingTheProblem) {
  const fs::path folder = fresh_test_folder();
  CliRun run = turntable(kSmall + "--frames 8 --range 5-9 -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.all().find("--range 5-9: frame 9 is past the last frame 7"), std::string::npos)
      << run.all();
  run = turntable(kSmall + "--shard 2/2 -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.all().find("--shard 2/2: K must be below N"), std::string::npos) << run.all();
  run = turntable(kSmall + "--method nope -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.all().find("--method nope: unknown method"), std::string::npos) << run.all();
  run = turntable(kSmall + "--compare --method eq2 -o " + folder.string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  // CLI::Range lets NaN through; a NaN camera made Embree abort (exit 134).
  for (const char* option : {"--azimuth nan ", "--elevation nan ", "--fov nan ", "--orbit inf "}) {
    run = turntable(kSmall + option + "-o " + folder.string());
    EXPECT_EQ(run.exit_code, 2) << option << run.all();
    EXPECT_NE(run.all().find("must be a finite number"), std::string::npos) << run.all();
  }
  EXPECT_TRUE(frame_files(folder).empty());
}

}  // namespace
}  // namespace skinray::test
