// Outputs are made only after every option and input is checked, temporary files of killed
// runs never count as frames, and memory is checked before work and bounded by a tile.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/images/image_output.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"
#include "tests/cli/cli_runner.h"
#include "tests/cli/small_disk.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

const std::string kSmallArm = "--scene arm --resolution 16 ";

// The pid of a process that has exited (and been reaped): no process has it for now.
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(TempNames, RecordHostAndProcess) {
  const AtomicOutput output("frame_0009.png");
  const std::string name = output.temp_path().filename().string();
  EXPECT_EQ(name.rfind(".frame_0009.tmp@", 0), 0u) << name;
  EXPECT_EQ(output.temp_path().extension(), ".png");
  const std::optional<TempFileOwner> owner = parse_temp_name(name);
  ASSERT_TRUE(owner);
  EXPECT_EQ(owner->host, this_host_name());
  EXPECT_EQ(owner->pid, ::getpid());
  EXPECT_FALSE(parse_temp_name("frame_0009.png"));
  EXPECT_FALSE(parse_temp_name(".frame_0009.tmp@host@x@0.png"));
  EXPECT_FALSE(parse_temp_name(".frame_0009.tmp@@12@0.png"));
}

// A link planted at the very name the output would write (here known; in a real run random)
// is not written through: another name is made instead, and the link's target is unchanged.
TEST(AtomicOutputWrite, ALinkAtTheTemporaryNameIsNotWrittenThrough) {
  const fs::path folder = fresh_folder("planted_temp_link");
  std::ofstream(folder / "victim.txt") << "precious";
  AtomicOutput output(folder / "out.bin");
  const fs::path planted = output.temp_path();
  fs::create_symlink(folder / "victim.txt", planted);
  const std::vector<unsigned char> bytes(100, 7);
  output.write(bytes);
  EXPECT_NE(output.temp_path(), planted);
  output.commit();
  EXPECT_EQ(read_file(folder / "victim.txt"), "precious");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(folder / "out.bin")));
  EXPECT_EQ(fs::file_size(folder / "out.bin"), bytes.size());
  // Two outputs of one name never share a temporary name.
  EXPECT_NE(AtomicOutput(folder / "a.png").temp_path(), AtomicOutput(folder / "a.png").temp_path());
}

TEST(AtomicOutputWrite, AFullDiskThrowsNamingTheFileAndLeavesNothing) {
  SmallDisk disk(std::size_t{1} << 20);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  disk.leave_free(8192);
  const std::vector<unsigned char> bytes(100000, 7);
  try {
    write_file_atomically(disk.path() / "big.bin", bytes);
    FAIL() << "a write past the free space must fail";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (disk.path() / "big.bin").string() + ": cannot write: No space left on device");
  }
  disk.make_room();
  EXPECT_EQ(files_in(disk.path()), std::vector<std::string>{});
  write_file_atomically(disk.path() / "big.bin", bytes);  // with room it is written
  EXPECT_EQ(fs::file_size(disk.path() / "big.bin"), bytes.size());
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(AtomicFolderCommit, AppearsUnderItsNameOnlyWhenCommitted) {
  const fs::path parent = fresh_folder("atomic_folder_new");
  const fs::path final_path = parent / "report";
  {
    AtomicFolder folder(final_path, false);
    EXPECT_EQ(files_in(parent), std::vector<std::string>{}) << "nothing before temp_path()";
    const fs::path temp = folder.temp_path();
    EXPECT_EQ(temp.parent_path(), parent);
    ASSERT_TRUE(parse_temp_name(temp.filename().string())) << temp;
    write_text(temp / "index.html", "new");
    EXPECT_FALSE(fs::exists(final_path));
    folder.commit();
  }
  EXPECT_EQ(files_in(parent), std::vector<std::string>{"report"});
  EXPECT_EQ(read_file(final_path / "index.html"), "new");

  const fs::path abandoned = parent / "abandoned";
  {
    AtomicFolder folder(abandoned, false);
    write_text(folder.temp_path() / "index.html", "half");
  }  // not committed: as if the run failed
  EXPECT_EQ(files_in(parent), std::vector<std::string>{"report"});
}

TEST(AtomicFolderCommit, ReplacesAReplaceableFolderWhole) {
  const fs::path parent = fresh_folder("atomic_folder_replace");
  const fs::path final_path = parent / "report";
  fs::create_directories(final_path / "frames");
  write_text(final_path / "old.txt", "old");
  write_text(final_path / "frames" / "f.png", "old");
  AtomicFolder folder(final_path, true);
  write_text(folder.temp_path() / "index.html", "new");
  folder.commit();
  EXPECT_EQ(files_in(final_path), std::vector<std::string>{"index.html"});
  EXPECT_EQ(files_in(parent), std::vector<std::string>{"report"}) << "the old one is removed";
}

TEST(AtomicFolderCommit, RefusesOtherFoldersAndFilesBeforeMakingAnything) {
  const fs::path parent = fresh_folder("atomic_folder_refuse");
  fs::create_directories(parent / "full");
  write_text(parent / "full" / "keep.txt", "mine");
  write_text(parent / "file", "a file");
  fs::create_directories(parent / "empty");
  EXPECT_THROW(AtomicFolder(parent / "full", false), InputError);
  EXPECT_THROW(AtomicFolder(parent / "file", true), InputError);
  EXPECT_THROW(AtomicFolder(parent / "missing" / "report", false), InputError);
  EXPECT_EQ(files_in(parent), (std::vector<std::string>{"empty", "file", "full"}));
  EXPECT_EQ(read_file(parent / "full" / "keep.txt"), "mine");
  AtomicFolder empty(parent / "empty", false);  // an empty folder may be replaced
  write_text(empty.temp_path() / "a", "a");
  empty.commit();
  EXPECT_EQ(files_in(parent / "empty"), std::vector<std::string>{"a"});
}

TEST(TurntableResume, LeftoverTempsOfDeadProcessesAreRemovedOthersListedNoneCount) {
  const fs::path frames = fresh_folder("leftover_temps");
  const std::string host = this_host_name();
  const std::string dead = ".frame_0001.tmp@" + host + "@" + std::to_string(dead_pid()) + "@0.png";
  const std::string other_host = ".frame_0002.tmp@another-host.example@4242@0.png";
  // Process 1 always runs: its temporary may still be being written.
  const std::string running = ".frame_0003.tmp@" + host + "@1@0.png";
  for (const std::string& name : {dead, other_host, running})
    std::ofstream(frames / name) << "partial frame";
  const CliRun run = run_skinray("turntable " + kSmallArm + "--frames 4 --size 64x48 --spp 1 -o " +
                                 frames.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("rendered 4 frames (0 already complete"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("removed 1 temporary file(s) of killed runs"), std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("ignored " + (frames / other_host).string()), std::string::npos);
  EXPECT_NE(run.err.find("ignored " + (frames / running).string()), std::string::npos);
  EXPECT_EQ(files_in(frames),
            (std::vector<std::string>{other_host, running, "frame_0000.png", "frame_0001.png",
                                      "frame_0002.png", "frame_0003.png", "turntable.json"}));
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(read_image(frames / ("frame_000" + std::to_string(k) + ".png")).width, 64);
}

TEST(ValidateFirst, AFailedTurntableCreatesNoFolder) {
  const fs::path parent = fresh_folder("validate_first");
  const fs::path frames = parent / "frames";
  for (const std::string& bad : std::vector<std::string>{
           "--time 99", "--anim nope", "--max-memory-mb 1 --size 4096x4096",
           "--gif " + (parent / "missing" / "t.gif").string(), "--range 3-9 --frames 4"}) {
    const CliRun run = run_skinray("turntable " + kSmallArm + bad + " -o " + frames.string());
    EXPECT_EQ(run.exit_code, 2) << bad << ": " << run.all();
    EXPECT_FALSE(fs::exists(frames)) << bad;
  }
  const CliRun size = run_skinray("turntable " + kSmallArm + "--size 0x0 -o " + frames.string());
  EXPECT_EQ(size.exit_code, 2);
  EXPECT_FALSE(fs::exists(frames));
}

TEST(ValidateFirst, CompareWhoseJsonIsAFolderWritesNothing) {
  const fs::path folder = fresh_folder("json_folder");
  fs::create_directories(folder / "c.json");
  const CliRun run = run_skinray("compare " + kSmallArm + "--size 64x48 --spp 1 -o " +
                                 (folder / "c.png").string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find((folder / "c.json").string() + ": cannot write: it is a folder"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(files_in(folder), std::vector<std::string>{"c.json"});
}

TEST(RenderMemory, OutputImagesAreCheckedBeforeAnyWork) {
  const fs::path folder = fresh_folder("memory_check");
  const CliRun render =
      run_skinray("render " + kSmallArm + "--size 4096x4096 --max-memory-mb 100 -o " +
                  (folder / "x.png").string());
  EXPECT_EQ(render.exit_code, 2) << render.all();
  // 4096^2 pixels x 31 bytes (float panel, layout, 8-bit copy, file): about 496 MB.
  EXPECT_NE(render.err.find("--size 4096x4096 with 1 panel image(s) needs about"),
            std::string::npos)
      << render.err;
  EXPECT_NE(render.err.find("more than --max-memory-mb 100"), std::string::npos) << render.err;
  // Five panels of 16384^2 need about 41.6 GB, and the two error panels' per-pixel angles 2 GB
  // more (4 bytes a pixel each; the samples' angles that an automatic scale keeps at fewer
  // samples would be 2 TB here, so the scale comes from a first pass instead); with the
  // close-up row (the default) ten panels.
  const CliRun compare = run_skinray("compare " + kSmallArm +
                                     "--size 16384x16384 --spp 1024 --max-memory-mb 30000 "
                                     "--focus none -o " +
                                     (folder / "c.png").string());
  EXPECT_EQ(compare.exit_code, 2) << compare.all();
  EXPECT_NE(compare.err.find("with 5 panel image(s) needs about 417"), std::string::npos)
      << compare.err;
  const CliRun close_ups = run_skinray("compare " + kSmallArm +
                                       "--size 16384x16384 --spp 1024 --max-memory-mb 30000 -o " +
                                       (folder / "c.png").string());
  EXPECT_EQ(close_ups.exit_code, 2) << close_ups.all();
  EXPECT_NE(close_ups.err.find("with 10 panel image(s) needs about 814"), std::string::npos)
      << close_ups.err;
  EXPECT_EQ(files_in(folder), std::vector<std::string>{});
}

TEST(RenderMemory, DoesNotGrowWithSamples) {
  // 512 x 512 pixels x 64 samples: 16.8 M samples, 46 bytes each when a whole frame's hits
  // were stored (770 MB); traced tile by tile it is a few MB.
  const fs::path folder = fresh_folder("memory_bound");
  const CliRun run = run_skinray("render " + kSmallArm + "--size 512x512 --spp 64 --threads 2 -o " +
                                 (folder / "x.png").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_LT(run.peak_rss_kb, 300 * 1024) << "peak " << run.peak_rss_kb / 1024 << " MB";
}

}  // namespace
}  // namespace skinray::test
