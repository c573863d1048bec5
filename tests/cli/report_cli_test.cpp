// `skinray report`: a folder with index.html and every file it names, complete or absent; an
// earlier report is replaced, any other folder is left alone; and the page works in a real
// browser (headless Chromium) with every image loaded.
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "renderer/figures/report_page.h"
#include "renderer/images/video_output.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"
#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

const std::string kSmallReport =
    "report --scene arm --resolution 16 --size 160x120 --spp 1 --turntable-frames 4 "
    "--turntable-size 96x72 -o ";

// Every src= and href= of the page, in order.
std::vector<std::string> referenced_files(const std::string& html) {
  std::vector<std::string> files;
  const std::regex reference("(?:src|href)=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), reference);
       it != std::sregex_iterator(); ++it)
    files.push_back((*it)[1]);
  return files;
}

TEST(ReportCli, WritesThePageAndEveryFileItNames) {
  const fs::path folder = fresh_test_folder() / "report";
  const CliRun run = run_skinray(kSmallReport + folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("index.html"), std::string::npos) << run.out;
  const std::string html = read_file(folder / "index.html");
  EXPECT_NE(html.find(kReportMarker), std::string::npos);
  const std::vector<std::string> files = referenced_files(html);
  for (const std::string name :
       {"compare.png", "turntable.gif", "stats.json", "errors_vs_exact.svg",
        "errors_vs_recomputed.svg", "errors_over_time.svg"})
    EXPECT_NE(std::find(files.begin(), files.end(), name), files.end()) << name;
  for (const std::string& name : files) {
    EXPECT_TRUE(fs::is_regular_file(folder / name)) << name;
    EXPECT_GT(fs::file_size(folder / name), 0u) << name;
  }
  // Nothing else: no scratch frames, no temporary files, in or beside the folder.
  std::set<std::string> expected(files.begin(), files.end());
  expected.insert("index.html");
  const std::vector<std::string> present = files_in(folder);
  EXPECT_EQ(std::set<std::string>(present.begin(), present.end()), expected);
  EXPECT_EQ(files_in(folder.parent_path()), std::vector<std::string>{"report"});
  // stats.json is what `stats --json --by-joint --over-time 32` prints.
  const nlohmann::json stats = nlohmann::json::parse(read_file(folder / "stats.json"));
  const CliRun reference =
      run_skinray("stats --scene arm --resolution 16 --json --by-joint --over-time 32");
  ASSERT_EQ(reference.exit_code, 0) << reference.all();
  EXPECT_EQ(stats, nlohmann::json::parse(reference.out));
  EXPECT_EQ(stats["over_time"].size(), 32u);
  EXPECT_NE(html.find(stats["joints"][0]["name"].get<std::string>()), std::string::npos)
      << "the worst joint is in the table";
  // The GIF has one subimage per turntable frame.
  OIIO::ImageBuf gif((folder / "turntable.gif").string());
  ASSERT_TRUE(gif.init_spec(gif.name(), 0, 0)) << gif.geterror();
  EXPECT_EQ(gif.nsubimages(), 4);
}

TEST(ReportCli, NoTurntableWithZeroFrames) {
  const fs::path folder = fresh_test_folder() / "r";
  const CliRun run = run_skinray(
      "report --scene arm --resolution 16 --size 160x120 --spp 1 --turntable-frames 0 -o " +
      folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_FALSE(fs::exists(folder / "turntable.gif"));
  EXPECT_EQ(read_file(folder / "index.html").find("turntable.gif"), std::string::npos);
}

TEST(ReportCli, AnEarlierReportIsReplacedWhole) {
  const fs::path folder = fresh_test_folder() / "report";
  ASSERT_EQ(run_skinray(kSmallReport + folder.string()).exit_code, 0);
  { std::ofstream(folder / "stale.txt") << "from an older version"; }
  const CliRun rerun = run_skinray(
      "report --scene twist --resolution 16 --size 160x120 --spp 1 --turntable-frames 0 -o " +
      folder.string());
  ASSERT_EQ(rerun.exit_code, 0) << rerun.all();
  EXPECT_FALSE(fs::exists(folder / "stale.txt"));
  EXPECT_FALSE(fs::exists(folder / "turntable.gif"));
  EXPECT_NE(read_file(folder / "index.html").find("twist"), std::string::npos);
  EXPECT_EQ(files_in(folder.parent_path()), std::vector<std::string>{"report"});
}

TEST(ReportCli, AFolderOfOtherFilesIsLeftAloneAndNothingIsWritten) {
  const fs::path folder = fresh_test_folder() / "photos";
  fs::create_directories(folder);
  { std::ofstream(folder / "holiday.jpg") << "not a report"; }
  const CliRun run = run_skinray(kSmallReport + folder.string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find(folder.string()), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("holds other files"), std::string::npos) << run.err;
  EXPECT_EQ(files_in(folder), std::vector<std::string>{"holiday.jpg"});
  EXPECT_EQ(files_in(folder.parent_path()), std::vector<std::string>{"photos"});
}

TEST(ReportCli, BadOptionsCreateNothing) {
  const fs::path parent = fresh_test_folder();
  for (const std::string bad :
       {"--turntable-size 96by72", "--turntable-frames -1", "--spp 0", "--scene nosuch"}) {
    const CliRun run =
        run_skinray("report --scene arm --resolution 16 " + bad + " -o " + (parent / "r").string());
    EXPECT_EQ(run.exit_code, 2) << bad << ": " << run.all();
    EXPECT_EQ(files_in(parent), std::vector<std::string>{}) << bad;
  }
}

// --- In a real browser ---------------------------------------------------------------------

std::optional<fs::path> chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
    if (std::optional<fs::path> path = find_on_path(name, std::getenv("PATH"))) return path;
  return std::nullopt;
}

// Runs the browser headless on `page` with `flags` and returns its standard output.
std::string run_browser(const fs::path& browser, const std::string& flags, const fs::path& page,
                        const fs::path& work) {
  const fs::path out = work / "browser.out";
  // The browser is a test tool, not the product: a shell line is fine here. As root (CI) it
  // needs --no-sandbox; a fresh profile keeps runs apart.
  const std::string command =
      "timeout 120 '" + browser.string() +
      "' --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run "
      "--allow-file-access-from-files --user-data-dir='" +
      (work / "profile").string() + "' --virtual-time-budget=10000 " + flags + " 'file://" +
      page.string() + "' > '" + out.string() + "' 2> '" + (work / "browser.err").string() + "'";
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command << "\n"
                                                             << read_file(work / "browser.err");
  return read_file(out);
}

TEST(ReportBrowser, EveryImageLoadsAndThePageIsNotBlank) {
  const std::optional<fs::path> browser = chromium();
  if (!browser)
    GTEST_SKIP() << "Chromium is not installed (Debian package chromium; .ci/run installs it): "
                    "the report is not checked in a browser";
  const fs::path work = fresh_test_folder();
  const fs::path folder = work / "report";
  ASSERT_EQ(run_skinray(kSmallReport + folder.string()).exit_code, 0);
  const std::string html = read_file(folder / "index.html");
  EXPECT_EQ(html.find("<script"), std::string::npos) << "the report itself has no script";

  // A test copy of the page, beside it, with a script that records each image's natural size
  // once everything has loaded: the DOM alone does not show a broken image.
  const std::string probe =
      "<script>addEventListener('load', () => { for (const img of document.images) "
      "img.setAttribute('data-loaded', img.complete && img.naturalWidth > 0 ? "
      "img.naturalWidth + 'x' + img.naturalHeight : 'broken'); });</script>";
  std::string copy = html;
  copy.insert(copy.find("</body>"), probe);
  const fs::path probe_page = folder / "probe.html";
  { std::ofstream(probe_page) << copy; }
  const std::string dom = run_browser(*browser, "--dump-dom", probe_page, work);
  const std::regex image("<img[^>]*src=\"([^\"]+)\"[^>]*>");
  int images = 0;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), image); it != std::sregex_iterator();
       ++it, ++images) {
    const std::string tag = (*it)[0];
    EXPECT_EQ(tag.find("data-loaded=\"broken\""), std::string::npos) << tag;
    EXPECT_TRUE(std::regex_search(tag, std::regex("data-loaded=\"[1-9][0-9]*x[1-9][0-9]*\"")))
        << tag;
  }
  EXPECT_GE(images, 2) << dom.substr(0, 2000);

  // A screenshot of the real page: not one flat colour.
  const fs::path shot = work / "shot.png";
  run_browser(*browser, "--window-size=1200,1600 --screenshot='" + shot.string() + "'",
              folder / "index.html", work);
  OIIO::ImageBuf screenshot(shot.string());
  ASSERT_TRUE(screenshot.read()) << screenshot.geterror();
  const OIIO::ImageBufAlgo::PixelStats pixels = OIIO::ImageBufAlgo::computePixelStats(screenshot);
  double spread = 0.0;
  for (float deviation : pixels.stddev) spread = std::max(spread, double(deviation));
  EXPECT_GT(spread, 0.05) << "the screenshot is blank";
}

}  // namespace
}  // namespace skinray::test
