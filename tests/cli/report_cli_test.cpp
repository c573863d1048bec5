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

#include "renderer/cli/command_line.h"
#include "renderer/figures/markup.h"
#include "renderer/figures/report_page.h"
#include "renderer/images/video_output.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"
#include "tests/cli/cli_runner.h"
#include "tests/cli/three_clip_arm.h"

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
       {"compare.png", "turntable.gif", "stats.json", "summary.json", "errors_vs_exact.svg",
        "errors_vs_recomputed.svg", "errors_over_time.svg", "errors_over_time_p99.svg",
        "errors_over_time_max.svg", "errors_over_time_over15.svg"})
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

// --- The summary, the animations table and compare's options -----------------------------

// `stats ARGS --json` parsed.
nlohmann::json stats_json(const std::vector<std::string>& arguments) {
  std::vector<std::string> all = {"stats"};
  all.insert(all.end(), arguments.begin(), arguments.end());
  all.push_back("--json");
  const CliRun run = run_skinray(all);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return nlohmann::json::parse(run.out);
}

std::string exact_seconds(double time) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", time);
  return text;
}

TEST(ReportCli, TheSummarysFiguresAreThoseOfStatsAndTheStillAtTheSameTime) {
  const fs::path folder = fresh_test_folder() / "my report";  // a space: quoted in command_line
  const std::vector<std::string> arguments = {
      "report",       "--scene", "arm", "--resolution",       "16", "--size",
      "160x120",      "--spp",   "1",   "--turntable-frames", "0",  "-o",
      folder.string()};
  const CliRun run = run_skinray(arguments);
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::json doc = nlohmann::json::parse(read_file(folder / "summary.json"));
  const nlohmann::json& summary = doc.at("summary");
  const nlohmann::json still = nlohmann::json::parse(read_file(folder / "compare.json"));

  // The time and region rule of compare: --time worst, --focus auto.
  EXPECT_EQ(summary.at("time_rule"), "worst");
  const nlohmann::json worst = stats_json({"--scene", "arm", "--resolution", "16"});
  EXPECT_EQ(summary.at("time").get<double>(), worst.at("time").get<double>());
  EXPECT_EQ(summary.at("region").at("joint"), still.at("render").at("focus").at("joint"));

  // Over every vertex: `stats` at that time, given as seconds, agrees with every figure.
  const nlohmann::json at = stats_json({"--scene", "arm", "--resolution", "16", "--time",
                                        exact_seconds(summary.at("time").get<double>())});
  EXPECT_EQ(at.at("time_rule"), "given");
  const nlohmann::json& approximations = summary.at("approximations");
  std::set<std::string> methods;
  for (const nlohmann::json& a : approximations) {
    const std::string method = a.at("method");
    methods.insert(method);
    const nlohmann::json& s = at.at("methods").at(method).at("vs_exact");
    EXPECT_NEAR(a.at("vertices_over_5").get<double>(), s.at("over5").get<double>(), 1e-12);
    EXPECT_NEAR(a.at("vertices_over_15").get<double>(), s.at("over15").get<double>(), 1e-12);
    EXPECT_NEAR(a.at("vertices_over_90").get<double>(), s.at("over90").get<double>(), 1e-12);
    EXPECT_NEAR(a.at("p95_deg").get<double>(), s.at("p95_deg").get<double>(), 1e-9);
    EXPECT_NEAR(a.at("max_deg").get<double>(), s.at("max_deg").get<double>(), 1e-9);
    EXPECT_LE(a.at("visible_over_15").get<double>(), a.at("visible_over_5").get<double>());
  }
  // eq2, eq3 and the engine's method (blended; with eq3 in one row when they agree).
  EXPECT_TRUE(methods.count("eq2") && methods.count("eq3")) << approximations;
  EXPECT_TRUE(methods.count("blended") ||
              approximations[1].at("label").get<std::string>().find("blended") != std::string::npos)
      << approximations;

  // Over the visible surface: the first approximation's shares are the still's candidates'
  // pixels over 5 and 15 degrees out of all their pixels (the same traced hits).
  double pixels = 0, over5 = 0, over15 = 0;
  for (const nlohmann::json& joint : still.at("render").at("focus").at("candidates")) {
    pixels += joint.at("pixels").get<double>();
    over5 += joint.at("pixels_over_5").get<double>();
    over15 += joint.at("pixels_over_15").get<double>();
  }
  ASSERT_GT(pixels, 0.0);
  EXPECT_NEAR(summary.at("visible_surface").at("pixels").get<double>(), pixels, 1e-6);
  EXPECT_EQ(approximations[0].at("method"), "eq2");
  EXPECT_NEAR(approximations[0].at("visible_over_5").get<double>(), over5 / pixels, 1e-9);
  EXPECT_NEAR(approximations[0].at("visible_over_15").get<double>(), over15 / pixels, 1e-9);

  // The verdict by its rule: exact where any share over 15 degrees is above 1%.
  bool exact_needed = false;
  for (const nlohmann::json& a : approximations)
    exact_needed |= a.at("visible_over_15").get<double>() > 0.01;
  const nlohmann::json& verdict = summary.at("verdict");
  EXPECT_EQ(verdict.at("method"), exact_needed ? "exact" : "blended");
  EXPECT_EQ(verdict.at("share_limit"), 0.01);
  const std::string html = read_file(folder / "index.html");
  EXPECT_NE(html.find(markup_escape(verdict.at("rule").get<std::string>())), std::string::npos);
  EXPECT_LT(html.find("<h2>Summary</h2>"), html.find("<h2>Character</h2>"));

  // How it was made: the command line as a shell takes it back, the version, the date.
  const std::string binary = skinray_binary().string();
  std::vector<const char*> argv = {binary.c_str()};
  for (const std::string& a : arguments) argv.push_back(a.c_str());
  EXPECT_EQ(summary.at("command_line"), cli::shell_command_line(int(argv.size()), argv.data()));
  EXPECT_NE(summary.at("command_line").get<std::string>().find("'" + folder.string() + "'"),
            std::string::npos);
  EXPECT_EQ(summary.at("version").get<std::string>().rfind("skinray ", 0), 0u);
  EXPECT_TRUE(
      std::regex_match(summary.at("date").get<std::string>(),
                       std::regex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z")));

  // The close-ups' thumbnails: the best-ranked candidates the focus rule accepts, the still's
  // own first, each an image in the folder that the page shows and links.
  const nlohmann::json& close_ups = doc.at("close_ups");
  ASSERT_GE(close_ups.size(), 1u);
  EXPECT_LE(close_ups.size(), 3u);
  EXPECT_EQ(close_ups[0].at("joint"), still.at("render").at("focus").at("joint"));
  for (const nlohmann::json& c : close_ups) {
    const std::string file = c.at("file");
    EXPECT_NE(file.find(c.at("joint").get<std::string>()), std::string::npos) << file;
    EXPECT_TRUE(fs::is_regular_file(folder / file)) << file;
    EXPECT_NE(html.find("<a href=\"" + file + "\"><img src=\"" + file + "\""), std::string::npos)
        << file;
  }
}

TEST(ReportCli, EveryAnimationOfAThreeClipFileIsInItsTableAtItsWorstTime) {
  const fs::path work = fresh_test_folder();
  const fs::path model = work / "three_clips.gltf";
  three_clip_arm().write_gltf(model);
  const fs::path folder = work / "report";
  const CliRun run =
      run_skinray("report " + model.string() + " --size 160x120 --spp 1 --turntable-frames 0 -o " +
                  folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::json doc = nlohmann::json::parse(read_file(folder / "summary.json"));
  const nlohmann::json& animations = doc.at("animations");
  ASSERT_EQ(animations.size(), kThreeClips.size());
  const std::string html = read_file(folder / "index.html");
  double weaker_p95 = -1.0;
  for (std::size_t k = 0; k < kThreeClips.size(); ++k) {
    const nlohmann::json& row = animations[k];
    const std::string name = kThreeClips[k].first;
    EXPECT_EQ(row.at("name"), name);
    EXPECT_EQ(row.at("index"), int(k));
    EXPECT_NE(html.find("<td>" + name + "</td>"), std::string::npos) << name;
    // Its worst time is the one --time worst gives that clip, and its figures stats' there.
    const nlohmann::json worst = stats_json({model.string(), "--anim", name});
    EXPECT_EQ(row.at("time").get<double>(), worst.at("time").get<double>()) << name;
    for (const char* method : {"eq2", "eq3", "blended"}) {
      const nlohmann::json& s = worst.at("methods").at(method).at("vs_exact");
      const nlohmann::json& r = row.at("methods").at(method);
      for (const char* key : {"p95_deg", "p99_deg", "max_deg", "over15"})
        EXPECT_NEAR(r.at(key).get<double>(), s.at(key).get<double>(), 1e-9)
            << name << " " << method << " " << key;
    }
    // Stronger clips, larger errors.
    const double p95 = row.at("methods").at("eq2").at("p95_deg").get<double>();
    EXPECT_GT(p95, weaker_p95) << name;
    weaker_p95 = p95;
  }
  // The page's clip is the first; its worst time is the still's.
  EXPECT_EQ(doc.at("summary").at("time").get<double>(), animations[0].at("time").get<double>());
}

TEST(ReportCli, TakesComparesFigureOptionsWithTheSameChecks) {
  const fs::path parent = fresh_test_folder();
  const fs::path folder = parent / "r";
  const std::string small = "--scene arm --resolution 16 --size 160x120 --spp 1 ";
  const CliRun run = run_skinray("report " + small +
                                 "--turntable-frames 0 --methods blended --diff --focus shoulder "
                                 "--time 0.75 -o " +
                                 folder.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::json still = nlohmann::json::parse(read_file(folder / "compare.json"));
  const nlohmann::json summary =
      nlohmann::json::parse(read_file(folder / "summary.json")).at("summary");
  EXPECT_EQ(still.at("time").get<double>(), 0.75);
  EXPECT_EQ(summary.at("time_rule"), "given");
  EXPECT_EQ(still.at("render").at("focus").at("joint"), "shoulder");
  EXPECT_EQ(summary.at("region").at("joint"), "shoulder");
  EXPECT_TRUE(still.at("render").contains("diff_panels"));
  // The same still as compare makes with those options.
  const fs::path compared = parent / "compare.png";
  ASSERT_EQ(
      run_skinray("compare " + small + "--methods blended --diff --focus shoulder --time 0.75 -o " +
                  compared.string())
          .exit_code,
      0);
  const nlohmann::json direct = nlohmann::json::parse(read_file(parent / "compare.json"));
  EXPECT_EQ(still.at("render").at("error_panels"), direct.at("render").at("error_panels"));
  EXPECT_EQ(still.at("render").at("diff_panels"), direct.at("render").at("diff_panels"));
  fs::remove(compared), fs::remove(parent / "compare.json"), fs::remove_all(folder);
  // Bad values: exit 2, compare's message, nothing written.
  for (const std::string bad :
       {"--methods bogus", "--focus nosuch", "--time 9", "--time later", "--methods rotation"}) {
    const CliRun report = run_skinray("report " + small + bad + " -o " + folder.string());
    const CliRun compare =
        run_skinray("compare " + small + bad + " -o " + (parent / "c.png").string());
    EXPECT_EQ(report.exit_code, 2) << bad << ": " << report.all();
    EXPECT_EQ(compare.exit_code, 2) << bad;
    EXPECT_EQ(report.err, compare.err) << bad;
    EXPECT_EQ(files_in(parent), std::vector<std::string>{}) << bad;
  }
  // With --focus none: no close-ups and no region, the summary's shares still made.
  ASSERT_EQ(
      run_skinray("report " + small + "--turntable-frames 0 --focus none -o " + folder.string())
          .exit_code,
      0);
  const nlohmann::json none = nlohmann::json::parse(read_file(folder / "summary.json"));
  EXPECT_TRUE(none.at("summary").at("region").is_null());
  EXPECT_TRUE(none.at("close_ups").empty());
  EXPECT_GT(none.at("summary").at("visible_surface").at("pixels").get<double>(), 0.0);
}

TEST(CommandLine, QuotesWordsSoThatAShellReadsThemBack) {
  EXPECT_EQ(cli::shell_quoted("--size"), "--size");
  EXPECT_EQ(cli::shell_quoted("out/a_b-1.5,x=y:z@h%"), "out/a_b-1.5,x=y:z@h%");
  EXPECT_EQ(cli::shell_quoted("my report"), "'my report'");
  EXPECT_EQ(cli::shell_quoted("it's"), "'it'\\''s'");
  EXPECT_EQ(cli::shell_quoted(""), "''");
  EXPECT_EQ(cli::shell_quoted("$HOME;rm"), "'$HOME;rm'");
  const char* argv[] = {"skinray", "report", "a b"};
  EXPECT_EQ(cli::shell_command_line(3, argv), "skinray report 'a b'");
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
