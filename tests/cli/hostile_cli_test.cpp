// What a hostile user or a shared machine does around skinray (issue 26): SPEC files that point
// elsewhere or are not files, expected images of any size, allocations that fail, planted
// links, signals mid-write and two runs at once in one folder.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/atomic_file.h"
#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A small valid PNG (the built-in arm) at `path`, and its bytes.
std::string victim_png(const fs::path& path) {
  const CliRun run =
      run_skinray("render --scene arm --resolution 8 --size 16x12 --spp 1 -o " + path.string());
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return read_file(path);
}

const std::string kCase = R"("scene": "arm", "size": "16x12", "spp": 1)";

TEST(CheckConfinement, ExpectedImagesAndModelsStayInsideTheirFoldersUnlessAllowed) {
  const fs::path root = fresh_test_folder(), folder = root / "spec";
  fs::create_directories(folder / "expected");
  const std::string victim = victim_png(root / "victim.png");
  fs::create_symlink(root / "victim.png", folder / "expected" / "link.png");
  write_text(root / "outside.gltf", "{}");
  struct Case {
    std::string spec, key;
  };
  const std::vector<Case> cases = {
      {R"({"cases": [{"name": "a", "expected": ")" + (root / "victim.png").string() + R"(", )" +
           kCase + "}]}",
       "expected: "},
      {R"({"cases": [{"name": "a", "expected": "../victim.png", )" + kCase + "}]}", "expected: "},
      {R"({"expected_folder": "..", "cases": [{"name": "victim", )" + kCase + "}]}",
       "expected_folder: "},
      {R"({"expected_folder": "expected", "cases": [{"name": "a", "expected": "link.png", )" +
           kCase + "}]}",
       "expected: "},
      {R"({"cases": [{"name": "a", "model": "../outside.gltf"}]})", "model: "}};
  for (const Case& c : cases) {
    write_text(folder / "spec.json", c.spec);
    const CliRun run = run_skinray("check " + (folder / "spec.json").string() + " --update");
    EXPECT_EQ(run.exit_code, 2) << c.spec << "\n" << run.all();
    EXPECT_NE(run.err.find(c.key), std::string::npos) << c.spec << "\n" << run.err;
    EXPECT_NE(run.err.find("--allow-outside-paths"), std::string::npos) << run.err;
    EXPECT_EQ(read_file(root / "victim.png"), victim) << "written through: " << c.spec;
  }
  // The user may allow it.
  write_text(folder / "spec.json", cases[1].spec);
  const CliRun allowed =
      run_skinray("check " + (folder / "spec.json").string() + " --update --allow-outside-paths");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.all();
}

TEST(CheckLimits, TheSpecIsABoundedRegularFileAndItsBytesAreNeverEchoed) {
  const fs::path folder = fresh_test_folder();
  const CliRun zero = run_skinray("check /dev/zero");
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.err.find("not a regular file"), std::string::npos) << zero.err;
  ASSERT_EQ(::mkfifo((folder / "fifo.json").c_str(), 0600), 0);
  const CliRun fifo = run_skinray("check " + (folder / "fifo.json").string());
  EXPECT_EQ(fifo.exit_code, 2) << "a FIFO nobody writes must not hang";
  EXPECT_NE(fifo.err.find("not a regular file (a FIFO)"), std::string::npos) << fifo.err;
  write_text(folder / "big.json", "{\"cases\": [" + std::string(std::size_t{2} << 20, ' ') + "]}");
  const CliRun big = run_skinray("check " + (folder / "big.json").string() + " --max-spec-mb 1");
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_NE(big.err.find("larger than 1 MB (--max-spec-mb)"), std::string::npos) << big.err;
  write_text(folder / "secret.json", "password=SECRET-WORDS-OF-THE-FILE");
  const CliRun secret = run_skinray("check " + (folder / "secret.json").string());
  EXPECT_EQ(secret.exit_code, 2);
  EXPECT_NE(secret.err.find("not JSON: syntax error at byte "), std::string::npos) << secret.err;
  EXPECT_EQ(secret.err.find("SECRET"), std::string::npos) << secret.err;
  EXPECT_EQ(secret.err.find("password"), std::string::npos) << secret.err;
}

TEST(CheckLimits, AnExpectedImageOfAnotherSizeIsNotDecoded) {
  const fs::path folder = fresh_test_folder();
  // 8000 x 8000 black pixels: a small file that decodes to 768 MB of floats.
  ASSERT_EQ(std::system(("oiiotool --create 8000x8000 3 -d uint8 -o " +
                         (folder / "huge.png").string() + " > /dev/null 2>&1")
                            .c_str()),
            0);
  ASSERT_LT(fs::file_size(folder / "huge.png"), std::uintmax_t{8} << 20);
  write_text(folder / "spec.json",
             R"({"cases": [{"name": "a", "expected": "huge.png", )" + kCase + "}]}");
  const CliRun run = run_skinray("check " + (folder / "spec.json").string());
  EXPECT_EQ(run.exit_code, 1) << run.all();
  EXPECT_NE(run.out.find("the expected image 8000x8000x3"), std::string::npos) << run.out;
  EXPECT_LT(run.peak_rss_kb, 400 * 1024) << "the expected image was decoded";
}

TEST(OutOfMemory, AFailedAllocationIsExitTwoNotACheckFailure) {
  const fs::path folder = fresh_test_folder();
  // With overcommit an allocation never fails here; under RLIMIT_AS it does, as it would on a
  // machine without overcommit. --max-memory-mb lets the images through the up-front check.
  const CliRun run = run_skinray(
      "render --scene arm --size 16384x16384 --spp 1 --max-memory-mb "
      "100000 -o " +
          (folder / "x.png").string(),
      {.address_space_limit = std::size_t{3} << 30});
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("out of memory"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(folder / "x.png"));
}

// Rounds of two real concurrent runs: before, the one that lost the race still went on whenever
// both passed the first check before either wrote the manifest.
TEST(TurntableManifest, OfTwoTurntablesStartedTogetherInOneFolderExactlyOneGoesOn) {
  for (int round = 0; round < 4; ++round) {
    const fs::path folder = fresh_test_folder() / ("frames" + std::to_string(round));
    const std::string common = "turntable --scene arm --resolution 8 --size 16x12 --spp 1 -o " +
                               folder.string() + " --frames ";
    CliRun sixty, thirty;
    std::thread a([&] { sixty = run_skinray(common + "6"); });
    std::thread b([&] { thirty = run_skinray(common + "3"); });
    a.join(), b.join();
    ASSERT_EQ((sixty.exit_code == 0) + (thirty.exit_code == 0), 1) << sixty.all() << "\n---\n"
                                                                   << thirty.all();
    const CliRun& loser = sixty.exit_code == 0 ? thirty : sixty;
    EXPECT_EQ(loser.exit_code, 2) << loser.all();
    EXPECT_NE(loser.err.find("holds a turntable of"), std::string::npos) << loser.err;
    const int frames = sixty.exit_code == 0 ? 6 : 3;
    const nlohmann::json manifest = nlohmann::json::parse(read_file(folder / "turntable.json"));
    EXPECT_EQ(manifest["frames"], frames);
    int pngs = 0;
    for (const std::string& name : files_in(folder)) pngs += name.ends_with(".png");
    EXPECT_EQ(pngs, frames) << "the frames are the manifest's turntable's";
  }
}

// A real SIGTERM while the MP4 is half written: a stand-in ffmpeg writes part of its output,
// signals skinray (its parent) and then waits on a FIFO only the test opens. skinray removes its
// temporaries and ends by the signal; nothing hidden is left, no MP4 appears.
TEST(Signals, ATerminatedRunLeavesNoTemporaries) {
  const fs::path folder = fresh_test_folder();
  fs::create_directories(folder / "bin");
  const fs::path fifo = folder / "hold.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path fake = folder / "bin" / "ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\nexec > /dev/null 2>&1\nfor a; do last=$a; done\n"
                         "echo partial > \"$last\"\nkill -TERM $PPID\nexec cat " +
                             fifo.string() + "\n";
  fs::permissions(fake, fs::perms::owner_all);
  const CliRun run =
      run_skinray("turntable --scene arm --resolution 8 --size 16x12 --spp 1 --frames 2 --mp4 " +
                      (folder / "turn.mp4").string() + " -o " + (folder / "frames").string(),
                  {.environment = {"PATH=" + (folder / "bin").string() + ":/usr/bin:/bin"}});
  // Releases the stand-in ffmpeg: opening the FIFO for writing ends its cat. Non-blocking, so
  // that a run that never started it cannot hang the test (ENXIO: no reader yet, or never).
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) {
      ::close(fd);
      break;
    }
    ::usleep(10000);  // waits for the stand-in to reach its cat; not a timing assumption
  }
  EXPECT_EQ(run.signal, SIGTERM) << run.exit_code << "\n" << run.all();
  EXPECT_FALSE(fs::exists(folder / "turn.mp4"));
  for (const fs::path& dir : {folder, folder / "frames"})
    for (const std::string& name : files_in(dir))
      EXPECT_FALSE(parse_temp_name(name)) << "left behind: " << (dir / name);
  EXPECT_TRUE(fs::exists(folder / "frames" / "frame_0001.png")) << "committed frames stay";
}

// Links planted at the temporary names a run would have used: the fork knows the pid the run
// will have, plants links to a victim file at every ".NAME.tmp@HOST@PID@N.EXT" (N up to 63) of
// every file the run writes, then execs skinray with a real ffmpeg. The victim is unchanged and
// every output is a regular file.
TEST(PlantedLinks, NoOutputIsWrittenThroughALink) {
  if (::access("/usr/bin/ffmpeg", X_OK) != 0)
    GTEST_SKIP() << "no /usr/bin/ffmpeg (Debian ffmpeg; .ci/run installs it): MP4 path skipped";
  const fs::path folder = fresh_test_folder(), frames = folder / "frames";
  fs::create_directories(frames);
  write_text(folder / "victim.txt", "precious");
  const std::string host = this_host_name();
  const fs::path binary = skinray_binary();
  std::vector<std::string> arguments = {binary.string(),
                                        "turntable",
                                        "--scene",
                                        "arm",
                                        "--resolution",
                                        "8",
                                        "--size",
                                        "32x24",
                                        "--spp",
                                        "1",
                                        "--frames",
                                        "2",
                                        "--mp4",
                                        (folder / "turn.mp4").string(),
                                        "--gif",
                                        (folder / "turn.gif").string(),
                                        "-o",
                                        frames.string()};
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string pid = std::to_string(::getpid());
    const std::vector<std::pair<fs::path, std::string>> outputs = {{folder / "turn", ".mp4"},
                                                                   {folder / "turn", ".gif"},
                                                                   {frames / "frame_0000", ".png"},
                                                                   {frames / "frame_0001", ".png"},
                                                                   {frames / "turntable", ".json"}};
    for (const auto& [stem, ext] : outputs)
      for (int n = 0; n < 64; ++n) {
        // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "." + string.
        std::string name(1, '.');
        name += stem.filename().string();
        name += ".tmp@" + host + "@" + pid + "@" + std::to_string(n) + ext;
        const fs::path link = stem.parent_path() / name;
        std::error_code ec;
        fs::create_symlink(folder / "victim.txt", link, ec);
      }
    std::vector<char*> argv;
    for (std::string& a : arguments) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1), ::dup2(null, 2);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(read_file(folder / "victim.txt"), "precious");
  for (const fs::path& output : {folder / "turn.mp4", folder / "turn.gif",
                                 frames / "frame_0000.png", frames / "turntable.json"}) {
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(output))) << output;
  }
  EXPECT_EQ(read_file(folder / "turn.mp4").substr(4, 4), "ftyp") << "a real MP4";
}

TEST(StaleTemporaries, ARunRemovesThoseOfDeadProcessesOfThisHostBeforeItWrites) {
  const fs::path folder = fresh_test_folder();
  const std::string host = this_host_name();
  // A child that has exited: its pid names no process (until reused, which takes a wrap).
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string stale = ".x.tmp@" + host + "@" + std::to_string(dead) + "@0.png";
  const std::string stale_folder = ".r.tmp@" + host + "@" + std::to_string(dead) + "@1";
  const std::string live = ".x.tmp@" + host + "@" + std::to_string(::getpid()) + "@0.png";
  write_text(folder / stale, "partial");
  fs::create_directories(folder / stale_folder / "inside");
  write_text(folder / live, "being written");
  const CliRun run = run_skinray("render --scene arm --resolution 8 --size 16x12 --spp 1 -o " +
                                 (folder / "x.png").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(files_in(folder), (std::vector<std::string>{live, "x.png"}));
}

// A Draco-compressed primitive whose stream is damaged (every byte after its header inverted):
// exit 2 naming the file and the primitive, no output, within 512 MB of address space.
TEST(BadDracoData, IsExitTwoNamingTheFileAndThePrimitive) {
  const fs::path folder = fresh_folder("bad_draco");
  std::string bytes =
      read_file(fs::path(SKINRAY_SOURCE_DIR) / "tests/data/compressed/arm.draco.glb");
  const uint32_t json_length = uint8_t(bytes[12]) | uint8_t(bytes[13]) << 8 |
                               uint8_t(bytes[14]) << 16 | uint32_t(uint8_t(bytes[15])) << 24;
  const nlohmann::json json = nlohmann::json::parse(bytes.substr(20, json_length));
  const int view =
      json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
  const std::size_t offset =
      20 + json_length + 8 + json["bufferViews"][view].value("byteOffset", 0);
  const std::size_t length = json["bufferViews"][view]["byteLength"];
  for (std::size_t i = 16; i < length; ++i) bytes[offset + i] = char(~bytes[offset + i]);
  const fs::path model = folder / "damaged.glb";
  write_text(model, bytes);
  CliOptions options;
  options.address_space_limit = std::size_t{512} << 20;
  options.watch_folder = folder;
  const CliRun run = run_skinray(
      {"pose", model.string(), "--method", "exact", "-o", (folder / "posed.ply").string()},
      options);
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find(model.string()), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("mesh 0 'arm' primitive 0 KHR_draco_mesh_compression: bad Draco data"),
            std::string::npos)
      << run.err;
  EXPECT_EQ(run.new_files, std::vector<std::string>{}) << "no output";
}

}  // namespace
}  // namespace skinray::test
