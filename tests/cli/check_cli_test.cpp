// `skinray check` end to end: SPEC files of small built-in renders against expected images made
// by `skinray render` (the same library calls), each threshold failing a case, a missing
// expected image, --update, the JUnit report (parsed with pugixml, which OpenImageIO ships),
// and bad SPECs refused before anything is rendered.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#define PUGIXML_HEADER_ONLY
#include <OpenImageIO/detail/pugixml/pugixml.hpp>

#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

const std::string kSmall = "--scene arm --size 64x48 --spp 1 ";

// expected/NAME.png rendered by `skinray render` with `options` after kSmall.
void render_expected(const fs::path& folder, const std::string& name,
                     const std::string& options = "") {
  fs::create_directories(folder / "expected");
  const CliRun run = run_skinray("render " + kSmall + options + " -o " +
                                 (folder / "expected" / (name + ".png")).string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
}

// A SPEC of the arm at 64x48, 1 sample, with `cases` (JSON objects, comma-separated).
fs::path write_spec(const fs::path& folder, const std::string& cases) {
  const fs::path spec = folder / "spec.json";
  write_text(spec, R"({"expected_folder": "expected",
    "defaults": {"scene": "arm", "size": "64x48", "spp": 1},
    "cases": [)" + cases +
                       "]}");
  return spec;
}

CliRun check(const fs::path& spec, const std::string& options = "") {
  return run_skinray("check " + spec.string() + " " + options);
}

TEST(CheckCli, ACaseRenderedAsTheRenderCommandRendersItPasses) {
  const fs::path folder = fresh_test_folder();
  render_expected(folder, "arm_exact");
  // The SPEC's error scale is fixed (60 degrees unless it says otherwise), the command's automatic.
  render_expected(folder, "arm_eq2_error", "--method eq2 --view error --bare --error-max 60");
  const fs::path spec = write_spec(folder, R"({"name": "arm_exact"},
      {"name": "arm_eq2_error", "method": "eq2", "view": "error", "fail": 0, "failpercent": 0})");
  const CliRun run = check(spec, "--out " + (folder / "out").string());
  EXPECT_EQ(run.exit_code, 0) << run.all();
  // The same library calls: not one code differs.
  EXPECT_NE(run.out.find("PASS arm_exact: 0 of 3072 pixels (0.000%)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("PASS arm_eq2_error: 0 of 3072 pixels"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("2 cases: 2 passed, 0 failed"), std::string::npos) << run.out;
  EXPECT_FALSE(fs::exists(folder / "out")) << "nothing written when all pass";
}

// The normal-map keys are the render command's options: bumps (--bumps), normal_map_transform,
// normal_maps (false: --no-normal-maps) and mapped (--mapped), each case passing to the bit.
TEST(CheckCli, NormalMapKeysAreTheRenderOptions) {
  const fs::path folder = fresh_test_folder();
  render_expected(folder, "bumps", "--bumps");
  render_expected(folder, "bumps_tbn", "--bumps --normal-map-transform tbn");
  render_expected(folder, "bumps_off", "--bumps --no-normal-maps");
  render_expected(folder, "bumps_eq2_mapped",
                  "--bumps --method eq2 --view error --bare --error-max 60 --mapped");
  const fs::path spec = write_spec(folder, R"({"name": "bumps", "bumps": true},
      {"name": "bumps_tbn", "bumps": true, "normal_map_transform": "tbn"},
      {"name": "bumps_off", "bumps": true, "normal_maps": false},
      {"name": "bumps_eq2_mapped", "bumps": true, "method": "eq2", "view": "error", "mapped": true})");
  const CliRun run = check(spec, "--out " + (folder / "out").string());
  EXPECT_EQ(run.exit_code, 0) << run.all();
  for (const char* name : {"bumps", "bumps_tbn", "bumps_off", "bumps_eq2_mapped"})
    EXPECT_NE(run.out.find("PASS " + std::string(name) + ": 0 of 3072 pixels"), std::string::npos)
        << name << "\n"
        << run.out;
  // Each key changes the image: the cases are not all one render.
  const CliRun swapped = check(write_spec(folder, R"({"name": "bumps", "bumps": true,
      "normal_map_transform": "tbn", "fail": 0, "failpercent": 0, "meanfail": 0})"));
  EXPECT_EQ(swapped.exit_code, 1) << swapped.all();
}

// An automatic error scale is each case's own, as `render --view error` makes it, even where
// cases share a trace.
TEST(CheckCli, AutomaticallyScaledErrorCasesEachKeepTheirOwnScale) {
  const fs::path folder = fresh_test_folder();
  render_expected(folder, "eq2_error", "--method eq2 --view error --bare");
  render_expected(folder, "eq3_error", "--method eq3 --view error --bare");
  const fs::path spec = write_spec(folder, R"(
      {"name": "eq2_error", "method": "eq2", "view": "error", "error_max": "auto", "fail": 0, "failpercent": 0},
      {"name": "eq3_error", "method": "eq3", "view": "error", "error_max": "auto", "fail": 0, "failpercent": 0})");
  const CliRun run = check(spec);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("2 cases: 2 passed, 0 failed"), std::string::npos) << run.out;
}

TEST(CheckCli, EachThresholdFailsACaseThatTheOthersPass) {
  const fs::path folder = fresh_test_folder();
  // Expected without the key light: most of the character differs, by up to a lot.
  render_expected(folder, "no_key", "--key 0");
  const std::string relaxed = R"("fail": 1, "failpercent": 100, "meanfail": 1)";
  const fs::path spec =
      write_spec(folder, R"({"name": "relaxed", "expected": "no_key.png", )" + relaxed + R"(},
      {"name": "by_failpercent", "expected": "no_key.png", "fail": 0.02, "failpercent": 1, "meanfail": 1},
      {"name": "by_hardfail", "expected": "no_key.png", )" +
                             relaxed + R"(, "hardfail": 0.05},
      {"name": "by_meanfail", "expected": "no_key.png", "fail": 1, "failpercent": 100, "meanfail": 0.002})");
  const fs::path out = folder / "out";
  const CliRun run = check(spec, "--out " + out.string());
  EXPECT_EQ(run.exit_code, 1) << run.all();
  EXPECT_NE(run.out.find("PASS relaxed"), std::string::npos) << run.out;
  for (const char* name : {"by_failpercent", "by_hardfail", "by_meanfail"}) {
    EXPECT_NE(run.out.find(std::string("FAIL ") + name), std::string::npos) << run.out;
    // The render, the amplified difference and the side by side are there and named.
    for (const std::string suffix : {".png", ".diff.png", ".side_by_side.png"}) {
      const fs::path file = out / (name + suffix);
      EXPECT_TRUE(fs::is_regular_file(file)) << file;
      EXPECT_NE(run.out.find(file.string()), std::string::npos) << run.out;
    }
  }
  EXPECT_FALSE(fs::exists(out / "relaxed.png"));
  EXPECT_NE(run.out.find("4 cases: 1 passed, 3 failed"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("3 of 4 cases failed"), std::string::npos) << run.err;
}

// "times" makes one case per time (the frames of an animation), each with its own image.
TEST(CheckCli, ATimesListIsOneCasePerTimeWithItsOwnImage) {
  const fs::path folder = fresh_test_folder();
  render_expected(folder, "bend_t0.5", "--time 0.5");
  render_expected(folder, "bend_t1", "--time 1");
  const fs::path spec = write_spec(folder, R"({"name": "bend", "times": [0.5, 1]})");
  const CliRun run = check(spec);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("PASS bend_t0.5: 0 of 3072 pixels"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("PASS bend_t1: 0 of 3072 pixels"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("2 cases: 2 passed, 0 failed"), std::string::npos) << run.out;
  // The other time's image under one name: that case alone fails (the arm bends most at 1 s).
  fs::copy_file(folder / "expected" / "bend_t0.5.png", folder / "expected" / "bend_t1.png",
                fs::copy_options::overwrite_existing);
  const CliRun swapped = check(spec, "--out " + (folder / "out").string());
  EXPECT_EQ(swapped.exit_code, 1) << swapped.all();
  EXPECT_NE(swapped.out.find("PASS bend_t0.5"), std::string::npos) << swapped.out;
  EXPECT_NE(swapped.out.find("FAIL bend_t1"), std::string::npos) << swapped.out;
  // times and time (or expected) together are ambiguous.
  const CliRun both = check(write_spec(folder, R"({"name": "bend", "times": [0.5], "time": 1.0})"));
  EXPECT_EQ(both.exit_code, 2) << both.all();
  EXPECT_NE(both.err.find("case 'bend': times:"), std::string::npos) << both.err;
}

TEST(CheckCli, AMissingExpectedImageFailsAndIsNamed) {
  const fs::path folder = fresh_test_folder();
  const fs::path spec = write_spec(folder, R"({"name": "absent"})");
  const CliRun run = check(spec, "--out " + (folder / "out").string());
  EXPECT_EQ(run.exit_code, 1) << run.all();
  EXPECT_NE(run.out.find("FAIL absent: expected image " +
                         (folder / "expected" / "absent.png").string() + " is missing"),
            std::string::npos)
      << run.out;
  EXPECT_TRUE(fs::is_regular_file(folder / "out" / "absent.png"));
}

// Without --out a failed case's images go to check_output beside the SPEC, wherever check runs
// from (not into the current folder, where they were once committed by accident).
TEST(CheckCli, WithoutOutAFailedCaseLeavesItsImagesBesideTheSpec) {
  const fs::path folder = fresh_test_folder();
  fs::create_directories(folder / "elsewhere");
  const fs::path spec = write_spec(folder, R"({"name": "absent"})");
  const CliRun run =
      run_skinray("check " + spec.string(), {.working_directory = folder / "elsewhere"});
  EXPECT_EQ(run.exit_code, 1) << run.all();
  EXPECT_TRUE(fs::is_regular_file(folder / "check_output" / "absent.png")) << run.out;
  EXPECT_TRUE(files_in(folder / "elsewhere").empty());
}

TEST(CheckCli, UpdateWritesMissingAndDifferingImagesOnlyAndSaysWhich) {
  const fs::path folder = fresh_test_folder();
  render_expected(folder, "same");
  render_expected(folder, "changed", "--ambient 0.5");
  const fs::path spec =
      write_spec(folder, R"({"name": "same"}, {"name": "changed"}, {"name": "new"})");
  const auto same_time = fs::last_write_time(folder / "expected" / "same.png");
  CliRun run = check(spec, "--update --out " + (folder / "out").string());
  EXPECT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("PASS same"), std::string::npos) << run.out;
  EXPECT_NE(
      run.out.find("UPDATED changed: updated " + (folder / "expected" / "changed.png").string()),
      std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("UPDATED new: updated"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("2 expected images updated"), std::string::npos) << run.out;
  EXPECT_EQ(fs::last_write_time(folder / "expected" / "same.png"), same_time);
  // What --update wrote is what a plain render writes, and the check now passes.
  render_expected(folder, "reference");
  EXPECT_EQ(read_file(folder / "expected" / "changed.png"),
            read_file(folder / "expected" / "reference.png"));
  run = check(spec);
  EXPECT_EQ(run.exit_code, 0) << run.all();
}

TEST(CheckCli, TheJUnitReportParsesWithOneTestcasePerCase) {
  const fs::path folder = fresh_test_folder();
  render_expected(folder, "good");
  render_expected(folder, "bad", "--key 0");
  const fs::path spec = write_spec(folder, R"({"name": "good"}, {"name": "bad <&>"},
      {"name": "absent"})");
  fs::copy_file(folder / "expected" / "bad.png", folder / "expected" / "bad <&>.png");
  const fs::path junit = folder / "report.xml";
  const CliRun run =
      check(spec, "--junit " + junit.string() + " --out " + (folder / "out").string());
  EXPECT_EQ(run.exit_code, 1) << run.all();
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(junit.c_str());
  ASSERT_TRUE(parsed) << parsed.description() << "\n" << read_file(junit);
  const pugi::xml_node suite = doc.child("testsuites").child("testsuite");
  EXPECT_STREQ(suite.attribute("name").value(), "spec");
  EXPECT_EQ(suite.attribute("tests").as_int(), 3);
  EXPECT_EQ(suite.attribute("failures").as_int(), 2);
  int cases = 0, failures = 0;
  for (const pugi::xml_node c : suite.children("testcase")) {
    ++cases;
    const pugi::xml_node failure = c.child("failure");
    if (failure) ++failures;
    EXPECT_EQ(bool(failure), std::string(c.attribute("name").value()) != "good")
        << c.attribute("name").value();
    if (std::string(c.attribute("name").value()) == "absent") {
      EXPECT_NE(std::string(failure.attribute("message").value()).find("is missing"),
                std::string::npos);
    }
  }
  EXPECT_EQ(cases, 3);
  EXPECT_EQ(failures, 2);
  EXPECT_TRUE(suite.find_child_by_attribute("testcase", "name", "bad <&>"));
}

TEST(CheckCli, ABadSpecIsRefusedBeforeAnythingIsRendered) {
  const fs::path folder = fresh_test_folder();
  const fs::path out = folder / "out";
  const auto refused = [&](const std::string& cases, const std::string& message) {
    const fs::path spec = write_spec(folder, cases);
    const CliRun run = check(spec, "--out " + out.string());
    EXPECT_EQ(run.exit_code, 2) << cases << "\n" << run.all();
    EXPECT_NE(run.err.find(spec.string() + ": " + message), std::string::npos) << cases << "\n"
                                                                               << run.err;
    EXPECT_FALSE(fs::exists(out));
  };
  refused(R"({"name": "a"}, {"name": "b", "colour": 1})", "case 'b': unknown key 'colour'");
  refused(R"({"name": "a", "spp": "four"})", "case 'a': spp: expected a whole number");
  refused(R"({"name": "a", "model": "absent.glb"})",
          "case 'a': model: " + (folder / "absent.glb").string() + " does not exist");
  refused(R"({"name": "a", "method": "eq9"})", "case 'a': ");
  refused(R"({"name": "a"}, {"name": "b", "scene": "elbow"})",
          "case 'b': scene: 'elbow' is not a built-in (arm");
  refused(R"({"name": "a", "view": "x"})", "case 'a': view: 'x': expected shaded, error");
  refused(R"({"name": "a"}, {"name": "a"})", "case 'a': a second case of this name");
  refused(R"({"spp": 1})", "case 1: expected an object with a \"name\" string");
  refused(R"({"name": "../a"})", "case '../a': name: use a plain file name");
  refused(R"({"name": "a", "focus": "auto"})", "case 'a': focus and diff go with");
  refused(R"({"name": "a", "normal_map_transform": "cofactor"})",
          "case 'a': normal_map_transform: 'cofactor' is not exact or tbn");
  refused(R"({"name": "a", "view": "error", "mapped": true, "reference": "limit"})",
          "case 'a': --mapped: the limit reference has no tangent frame");
  // Found only with the character loaded, and still before any case renders or writes.
  refused(R"({"name": "a"}, {"name": "b", "view": "compare", "focus": "knee"})",
          "case 'b': focus: ");
  refused(R"({"name": "a"}, {"name": "b", "animation": "nosuch"})", "case 'b': ");
  write_text(folder / "broken.json", "{\"cases\": [");
  const CliRun run = check(folder / "broken.json");
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("broken.json: not JSON"), std::string::npos) << run.err;
}

TEST(CheckCli, ModelPathsResolveInTheSpecFolder) {
  const fs::path folder = fresh_test_folder();
  fs::create_directories(folder / "sub");
  // A tiny glTF is not at hand without a model: a file that exists but is not glTF proves the
  // path was found there (the loader, not the SPEC check, refuses it).
  write_text(folder / "sub" / "m.gltf", "{}");
  write_text(folder / "sub" / "spec.json", R"({"cases": [{"name": "m", "model": "m.gltf"}]})");
  const CliRun run = check(folder / "sub" / "spec.json", "--out " + (folder / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_EQ(run.err.find("does not exist"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find((folder / "sub" / "m.gltf").string()), std::string::npos) << run.err;
}

}  // namespace
}  // namespace skinray::test
