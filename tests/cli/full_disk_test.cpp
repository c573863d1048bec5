// Every output of every command is complete under its final name or absent when the disk
// fills (or a write fails at any byte): exit code 2, a message naming the file and the cause,
// no temporary file left, and a file that existed before left as it was.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "renderer/images/image_output.h"
#include "tests/cli/cli_runner.h"
#include "tests/cli/small_disk.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kDiskBytes = std::size_t{8} << 20;
const std::string kArm = "--scene arm --resolution 16 ";

// A write that fails after `room` bytes: on a tmpfs with that much free space where it can be
// mounted (the real case), else by RLIMIT_FSIZE (then `room` is exact to the byte).
class FullDisk : public ::testing::Test {
 protected:
  FullDisk() : disk_(kDiskBytes) {}

  CliRun run_with_room(const std::string& arguments, std::size_t room, CliOptions options = {}) {
    if (disk_.mounted()) {
      disk_.leave_free(room);
    } else {
      options.file_size_limit = room;
    }
    CliRun run = run_skinray(arguments, options);
    disk_.make_room();
    return run;
  }
  // What the message gives as the cause.
  std::string cause() const {
    return disk_.mounted() ? "No space left on device" : "File too large";
  }
  // The entries of the disk besides the filler.
  std::vector<std::string> files() const {
    std::vector<std::string> names = files_in(disk_.path());
    std::erase(names, ".filler");
    return names;
  }
  const fs::path& dir() const { return disk_.path(); }
  // Room at which a write of `bytes` fails, from the start to the last byte.
  std::vector<std::size_t> failing_rooms(std::size_t bytes) const {
    if (disk_.mounted()) return {0, bytes / 3, bytes / 2};  // tmpfs rounds room to pages
    return {0, 1, bytes / 2, bytes - 1};
  }

  SmallDisk disk_;
};

// The size of the output when the disk has room, in a folder of this test's own (tests run in
// parallel).
std::size_t size_of_output(const std::string& arguments, const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path folder = fresh_folder(std::string("full_disk_reference.") + test->name());
  const CliRun run = run_skinray(arguments + (folder / name).string());
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return fs::file_size(folder / name);
}

TEST_F(FullDisk, RenderFailsCleanlyInEveryFormat) {
  for (const std::string name : {"x.png", "x.jpg", "x.exr", "x.tif"}) {
    const std::string arguments = "render " + kArm + "--size 320x240 --spp 1 -o ";
    const std::size_t bytes = size_of_output(arguments, name);
    for (std::size_t room : failing_rooms(bytes)) {
      const CliRun run = run_with_room(arguments + (dir() / name).string(), room);
      EXPECT_EQ(run.exit_code, 2) << name << " room " << room << ": " << run.all();
      EXPECT_NE(run.err.find((dir() / name).string() + ": cannot write: " + cause()),
                std::string::npos)
          << run.err;
      EXPECT_EQ(run.out.find("wrote"), std::string::npos);
      EXPECT_EQ(files(), std::vector<std::string>{}) << name << " room " << room;
    }
  }
}

TEST_F(FullDisk, BakeFailsCleanlyInBothFormats) {
  const std::string model = std::string(SKINRAY_SOURCE_DIR) + "/tests/data/compressed/arm.gltf";
  for (const std::string name : {"baked.glb", "baked.gltf"}) {
    const std::string arguments = "bake " + model + " -o ";
    const std::size_t bytes = size_of_output(arguments, name);
    for (std::size_t room : failing_rooms(bytes)) {
      const CliRun run = run_with_room(arguments + (dir() / name).string(), room);
      EXPECT_EQ(run.exit_code, 2) << name << " room " << room << ": " << run.all();
      EXPECT_NE(run.err.find((dir() / name).string() + ": cannot write: " + cause()),
                std::string::npos)
          << run.err;
      EXPECT_EQ(files(), std::vector<std::string>{}) << name << " room " << room;
    }
  }
}

TEST_F(FullDisk, AFileThatExistedIsLeftAsItWas) {
  const fs::path image = dir() / "x.png";
  { std::ofstream(image) << "the old image"; }
  const CliRun run =
      run_with_room("render " + kArm + "--size 320x240 --spp 1 -o " + image.string(), 4096);
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_EQ(read_file(image), "the old image");
  EXPECT_EQ(files(), std::vector<std::string>{"x.png"});
}

TEST_F(FullDisk, CompareWritesStillAndJsonTogetherOrNeither) {
  const std::string arguments = "compare " + kArm + "--size 160x120 --spp 1 -o ";
  const std::size_t png = size_of_output(arguments, "c.png");
  // Room for the JSON (a few KB) but not the still, and room for neither.
  for (std::size_t room : {std::size_t{0}, png / 2}) {
    const CliRun run = run_with_room(arguments + (dir() / "c.png").string(), room);
    EXPECT_EQ(run.exit_code, 2) << run.all();
    EXPECT_NE(run.err.find(": cannot write: " + cause()), std::string::npos) << run.err;
    EXPECT_EQ(files(), std::vector<std::string>{}) << "room " << room;
  }
}

TEST_F(FullDisk, ReportFolderAppearsWholeOrNotAtAll) {
  const std::string arguments =
      "report " + kArm + "--size 160x120 --spp 1 --turntable-frames 3 --turntable-size 64x48 -o ";
  const fs::path reference = fresh_folder("full_disk_report_reference") / "report";
  ASSERT_EQ(run_skinray(arguments + reference.string()).exit_code, 0);
  // A disk fills with the whole folder; a file size limit stops at the largest file.
  std::size_t total = 0, largest = 0;
  for (const std::string& name : files_in(reference)) {
    total += fs::file_size(reference / name);
    largest = std::max(largest, static_cast<std::size_t>(fs::file_size(reference / name)));
  }
  for (std::size_t room : failing_rooms(disk_.mounted() ? total : largest)) {
    const CliRun run = run_with_room(arguments + (dir() / "report").string(), room);
    EXPECT_EQ(run.exit_code, 2) << "room " << room << ": " << run.all();
    EXPECT_NE(run.err.find(": cannot write: " + cause()), std::string::npos) << run.err;
    EXPECT_EQ(files(), std::vector<std::string>{}) << "room " << room;
  }
}

TEST_F(FullDisk, TurntableFramesAreCompleteOrAbsentAndARerunRedoesTheRest) {
  const std::string arguments = "turntable " + kArm + "--frames 6 --size 160x120 --spp 1 -o ";
  const fs::path reference = fresh_folder("full_disk_turntable_reference");
  ASSERT_EQ(run_skinray(arguments + reference.string()).exit_code, 0);
  const std::size_t frame = fs::file_size(reference / "frame_0000.png");

  const fs::path frames = dir() / "frames";
  // Room for two and a half frames on the disk (half a frame with a file size limit).
  const CliRun failed =
      run_with_room(arguments + frames.string(), disk_.mounted() ? 5 * frame / 2 : frame / 2);
  EXPECT_EQ(failed.exit_code, 2) << failed.all();
  EXPECT_NE(failed.err.find(": cannot write: " + cause()), std::string::npos) << failed.err;
  int complete = 0;
  for (const std::string& name : files_in(frames)) {
    if (name == "turntable.json") continue;  // the manifest (compared after the rerun)
    ASSERT_EQ(name.rfind("frame_", 0), 0u) << "no temporary file is left: " << name;
    EXPECT_EQ(read_file(frames / name), read_file(reference / name)) << name << " is complete";
    ++complete;
  }
  EXPECT_LT(complete, 6);

  const CliRun rerun = run_skinray(arguments + frames.string());
  ASSERT_EQ(rerun.exit_code, 0) << rerun.all();
  const std::string skipped = std::to_string(complete) + " already complete, skipped)";
  EXPECT_NE(rerun.out.find(skipped), std::string::npos) << rerun.out;
  EXPECT_EQ(files_in(frames), files_in(reference));
  for (const std::string& name : files_in(reference))
    EXPECT_EQ(read_file(frames / name), read_file(reference / name)) << name;
}

TEST_F(FullDisk, GifFailsCleanlyAndLeavesTheFrames) {
  const std::string turntable = "turntable " + kArm + "--frames 4 --size 96x72 --spp 1 -o ";
  const fs::path reference = fresh_folder("full_disk_gif_reference");
  ASSERT_EQ(run_skinray(turntable + (reference / "frames").string() + " --gif " +
                        (reference / "t.gif").string())
                .exit_code,
            0);
  const std::size_t gif = fs::file_size(reference / "t.gif");
  const fs::path frames = dir() / "frames";
  ASSERT_EQ(run_skinray(turntable + frames.string()).exit_code, 0);
  for (std::size_t room : failing_rooms(gif)) {
    const CliRun run =
        run_with_room(turntable + frames.string() + " --gif " + (dir() / "t.gif").string(), room);
    EXPECT_EQ(run.exit_code, 2) << run.all();
    EXPECT_NE(run.err.find((dir() / "t.gif").string() + ": cannot write: " + cause()),
              std::string::npos)
        << run.err;
    EXPECT_EQ(files(), std::vector<std::string>{"frames"}) << "room " << room;
    EXPECT_EQ(files_in(frames), files_in(reference / "frames"));
  }
}

TEST_F(FullDisk, PoseMeshFailsCleanly) {
  for (const std::string name : {"m.ply", "m.obj"}) {
    const std::string arguments = "pose " + kArm + "--method exact --out ";
    const std::size_t bytes = size_of_output(arguments, name);
    for (std::size_t room : failing_rooms(bytes)) {
      const CliRun run = run_with_room(arguments + (dir() / name).string(), room);
      EXPECT_EQ(run.exit_code, 2) << run.all();
      EXPECT_NE(run.err.find((dir() / name).string() + ": cannot write: " + cause()),
                std::string::npos)
          << run.err;
      EXPECT_EQ(files(), std::vector<std::string>{}) << name << " room " << room;
    }
  }
}

TEST_F(FullDisk, StatsJsonToAFullDiskExitsTwo) {
  const fs::path json = dir() / "stats.json";
  const CliRun run = run_with_room("stats " + kArm + "--json", 0, {.stdout_file = json});
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("standard output: cannot write: " + cause()), std::string::npos)
      << run.err;
}

}  // namespace
}  // namespace skinray::test
