// `skinray render` and `skinray compare` end to end: outputs, layout sizes, exit codes.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "renderer/figures/panel_size.h"
#include "renderer/images/image_output.h"
#include "renderer/tracing/auto_scale.h"
#include "scenes/builtin_characters.h"
#include "skinning/posing.h"
#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

int run(const std::string& arguments) {
  return run_skinray(arguments).exit_code;
}

TEST(CompareCli, MethodsAddPanelsAfterEq2AndEq3) {
  const fs::path folder = fresh_folder("methods");
  const fs::path still = folder / "c.png";
  // The scaled arm: its bones scale, so that eq3 and blended differ (else they share a panel).
  ASSERT_EQ(run("compare --scene scale --resolution 16 --size 80x60 --spp 1 --methods "
                "blended,eq3 -o " +
                still.string()),
            0);
  std::ifstream json_file(folder / "c.json");
  ASSERT_TRUE(json_file) << "the statistics are written beside the image";
  const nlohmann::json doc = nlohmann::json::parse(json_file);
  std::vector<std::string> panels;
  for (const auto& panel : doc["render"]["error_panels"]) panels.push_back(panel["method"]);
  EXPECT_EQ(panels, (std::vector<std::string>{"eq2", "eq3", "blended"}));
  // Seven panels of 80 pixels: exact, eq2, eq3, blended and three error views.
  EXPECT_GE(read_image(still).width, 7 * 80);
  EXPECT_LT(read_image(still).width, 8 * 80 + 60);
}

TEST(CompareCli, FocusAddsACloseUpRowRecordedInTheJson) {
  const fs::path folder = fresh_folder("focus_rows");
  const std::string common = "compare --scene arm --resolution 16 --size 80x60 --spp 1 -o ";
  ASSERT_EQ(run(common + (folder / "auto.png").string()), 0) << "--focus auto is the default";
  ASSERT_EQ(run(common + (folder / "elbow.png").string() + " --focus elbow"), 0);
  ASSERT_EQ(run(common + (folder / "none.png").string() + " --focus none"), 0);
  const auto json = [&](const char* name) {
    std::ifstream in(folder / (std::string(name) + ".json"));
    return nlohmann::json::parse(in)["render"]["focus"];
  };
  const nlohmann::json automatic = json("auto"), elbow = json("elbow"), none = json("none");
  EXPECT_TRUE(none.is_null());
  ASSERT_TRUE(automatic.is_object());
  for (const char* key : {"joint", "index", "region", "visible_vertices", "window", "visible_error",
                          "p95_deg", "max_deg", "candidates"})
    EXPECT_TRUE(automatic.contains(key)) << key;
  EXPECT_EQ(automatic["method"], "eq2");
  EXPECT_GT(automatic["visible_vertices"].get<int>(), 0);
  // A window of the full view's field, smaller than it.
  const auto& window = automatic["window"];
  const double width = window["hi"][0].get<double>() - window["lo"][0].get<double>();
  const double height = window["hi"][1].get<double>() - window["lo"][1].get<double>();
  EXPECT_GT(width, 0.0);
  EXPECT_GT(height, 0.0);
  EXPECT_LT(width * height, 1.0) << "narrower than the full view";
  EXPECT_EQ(automatic["joint"], automatic["candidates"][0]["joint"]);
  EXPECT_EQ(elbow["joint"], "elbow");
  EXPECT_EQ(elbow["index"], 2);
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(elbow["region"]["lo"][k].get<double>(), elbow["region"]["hi"][k].get<double>());
  // One row of 60-pixel panels, or two.
  const int one_row = read_image(folder / "none.png").height;
  // The close-up row's height follows its region's shape: at least a third of the width.
  EXPECT_GE(read_image(folder / "auto.png").height, one_row + 80 / 3);
  EXPECT_GE(read_image(folder / "elbow.png").height, one_row + 80 / 3);
  EXPECT_EQ(read_image(folder / "auto.png").width, read_image(folder / "none.png").width);
}

TEST(CompareCli, FocusOnAnUnknownJointExitsTwoListingTheJointsAndWritesNothing) {
  const fs::path folder = fresh_folder("focus_unknown");
  const CliRun result =
      run_skinray("compare --scene arm --resolution 16 --size 80x60 --spp 1 --focus knee -o " +
                  (folder / "c.png").string());
  EXPECT_EQ(result.exit_code, 2) << result.all();
  EXPECT_NE(result.err.find("--focus"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("'knee'"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("the joints are: shoulder, elbow"), std::string::npos) << result.err;
  EXPECT_EQ(files_in(folder), std::vector<std::string>{});
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream file(path);
  return file ? nlohmann::json::parse(file) : nlohmann::json();
}

TEST(CompareCli, WithoutSizeThePanelTakesTheFiguresShapeAndTheScaleIsAutomatic) {
  const fs::path folder = fresh_folder("compare_auto");
  const fs::path still = folder / "auto.png";
  ASSERT_EQ(run("compare --scene arm --resolution 16 --spp 1 --diff -o " + still.string()), 0);
  const nlohmann::json doc = read_json(folder / "auto.json");
  ASSERT_TRUE(doc.contains("render"));
  const nlohmann::json& render = doc["render"];
  // The size the library computes for the posed arm at the default framing.
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const PosedCharacter posed =
      pose_character(prepared, sample_frame_pose(arm, 0, doc["time"].get<double>()), {});
  CameraFraming framing;
  framing.azimuth_deg = render["azimuth_deg"].get<float>();  // the facing's
  const PanelSize size = auto_panel_size(posed.bounds, framing);
  EXPECT_NE(size.width, 640);  // not the fixed default: the test would not tell them apart
  EXPECT_EQ(render["panel_width"], size.width);
  EXPECT_EQ(render["panel_height"], size.height);
  EXPECT_EQ(render["size"], "auto");
  // Seven panels of that width: exact, eq2, eq3, two error views, two differences.
  const Image image = read_image(still);
  EXPECT_GE(image.width, 7 * size.width);
  EXPECT_LT(image.width, 8 * size.width);
  // The automatic scale: a 1-2-5 step of at least 1 degree, recorded as used and as asked.
  EXPECT_EQ(render["error_max"], "auto");
  const double scale = render["error_max_deg"];
  EXPECT_GE(scale, 1.0);
  EXPECT_DOUBLE_EQ(round_up_125(scale), scale);
  // The 99th percentile is at most the largest pixel error.
  double pixel_max = 0.0;
  for (const auto& panel : render["error_panels"])
    pixel_max = std::max(pixel_max, panel["pixel_max_deg"].get<double>());
  EXPECT_LE(scale, std::max(1.0, round_up_125(pixel_max)));
  ASSERT_EQ(render["diff_panels"].size(), 2u);
  EXPECT_EQ(render["diff_panels"][0]["method"], "eq2");
  const double diff_max = render["diff_max"];
  EXPECT_DOUBLE_EQ(round_up_125(diff_max), diff_max);
  EXPECT_LE(render["diff_panels"][1]["darkest"].get<double>(), 0.0);

  // --size and a number fix them.
  const fs::path fixed = folder / "fixed.png";
  ASSERT_EQ(run("compare --scene arm --resolution 16 --spp 1 --size 80x60 --error-max 30 -o " +
                fixed.string()),
            0);
  const nlohmann::json fixed_doc = read_json(folder / "fixed.json");
  EXPECT_EQ(fixed_doc["render"]["panel_width"], 80);
  EXPECT_EQ(fixed_doc["render"]["panel_height"], 60);
  EXPECT_EQ(fixed_doc["render"]["size"], "fixed");
  EXPECT_EQ(fixed_doc["render"]["error_max"], 30.0);
  EXPECT_EQ(fixed_doc["render"]["error_max_deg"], 30.0);
  EXPECT_FALSE(fixed_doc["render"].contains("diff_panels"));
  // A bad scale is refused before any output.
  const CliRun bad =
      run_skinray("compare --scene arm --error-max much -o " + (folder / "bad.png").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.all().find("--error-max much"), std::string::npos) << bad.all();
  EXPECT_FALSE(fs::exists(folder / "bad.png"));
}

TEST(RenderCli, WithoutSizeTheImageTakesTheFiguresShape) {
  const fs::path folder = fresh_folder("render_auto");
  const CliRun done = run_skinray(
      "render --scene arm --resolution 16 --spp 1 --view error "
      "--method eq2 --bare -o " +
      (folder / "e.png").string());
  ASSERT_EQ(done.exit_code, 0) << done.all();
  const Image image = read_image(folder / "e.png");
  EXPECT_NE(image.width, 640);
  EXPECT_NEAR(double(image.width) * image.height, kAutoPanelPixels, 0.01 * kAutoPanelPixels);
  EXPECT_NE(done.out.find("colour scale 0 to "), std::string::npos) << done.out;
}

TEST(RenderCli, ErrorViewHasItsColourBarUnlessBare) {
  const fs::path folder = fresh_folder("error_view");
  const std::string common =
      "render --scene scale --resolution 16 --size 80x60 --spp 1 "
      "--method eq3 --view error -o ";
  ASSERT_EQ(run(common + (folder / "bar.png").string()), 0);
  ASSERT_EQ(run(common + (folder / "bare.png").string() + " --bare"), 0);
  const Image bar = read_image(folder / "bar.png"), bare = read_image(folder / "bare.png");
  EXPECT_EQ(bare.width, 80);
  EXPECT_EQ(bare.height, 60);
  EXPECT_GT(bar.height, 60 + 30) << "caption and colour bar below the map";
}

TEST(CompareCli, TheToneCurveAndTheMaterialAreNamedInTheJson) {
  const fs::path folder = fresh_folder("tone");
  const auto render = [&](const std::string& name, const std::string& options) {
    EXPECT_EQ(run("compare --resolution 16 --size 80x60 --spp 1 " + options + " -o " +
                  (folder / (name + ".png")).string()),
              0)
        << options;
    return read_json(folder / (name + ".json"))["render"];
  };
  const nlohmann::json shoulder = render("shoulder", "");
  EXPECT_EQ(shoulder["material"], "uniform");
  EXPECT_EQ(shoulder["tone"]["curve"], "shoulder");
  EXPECT_EQ(shoulder["tone"]["exposure"], 1.0);
  EXPECT_EQ(shoulder["tone"]["knee"], 0.5);
  const double white = shoulder["tone"]["white"];
  EXPECT_GT(white, 2.0);  // three lights: the bound is far above 1
  // The white point is 1.25 times the exposed bound: twice the exposure, twice the white.
  EXPECT_NEAR(double(render("exposed", "--exposure 2")["tone"]["white"]), 2.0 * white, 1e-5);
  // Every light off: nothing can pass ka C < 1, and the curve is the identity (white 1).
  EXPECT_EQ(render("dark", "--key 0 --fill 0 --rim 0")["tone"]["white"], 1.0);
  EXPECT_EQ(render("none", "--tone none")["tone"],
            nlohmann::json({{"curve", "none"}, {"exposure", 1.0}}));
  EXPECT_EQ(render("gltf", "--material gltf")["material"], "gltf");

  const fs::path bad = fresh_folder("tone_bad");
  for (const char* options : {"--tone clip", "--material shiny", "--exposure 0", "--exposure nan"})
    EXPECT_EQ(
        run(std::string("compare --size 80x60 ") + options + " -o " + (bad / "c.png").string()), 2)
        << options;
  EXPECT_TRUE(fs::is_empty(bad));
}

TEST(RenderCli, BadOutputOrValuesExitTwoAndWriteNothing) {
  const fs::path folder = fresh_folder("bad");
  EXPECT_EQ(run("render --size 80x60 -o " + (folder / "missing" / "x.png").string()), 2);
  EXPECT_EQ(run("render --size 80x60 -o " + (folder / "x.bmpx").string()), 2);
  EXPECT_EQ(run("render --size 80x60 --azimuth nan -o " + (folder / "x.png").string()), 2);
  EXPECT_EQ(run("compare --size 80x60 --methods bogus -o " + (folder / "c.png").string()), 2);
  EXPECT_EQ(run("render --size 80x0 -o " + (folder / "x.png").string()), 2);
  EXPECT_TRUE(fs::is_empty(folder)) << "no output and no temporary file is left";
}

}  // namespace
}  // namespace skinray::test
