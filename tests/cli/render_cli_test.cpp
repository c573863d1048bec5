// `skinray render` and `skinray compare` end to end: outputs, layout sizes, exit codes.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "renderer/image_output.h"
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
  ASSERT_EQ(run("compare --scene arm --resolution 16 --size 80x60 --spp 1 --methods "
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
  for (const char* key :
       {"joint", "index", "region", "visible_vertices", "fov_deg", "p95_deg", "max_deg"})
    EXPECT_TRUE(automatic.contains(key)) << key;
  EXPECT_EQ(automatic["method"], "eq2");
  EXPECT_GT(automatic["visible_vertices"].get<int>(), 0);
  EXPECT_LT(automatic["fov_deg"].get<double>(), 30.0) << "narrower than the full view's";
  EXPECT_EQ(elbow["joint"], "elbow");
  EXPECT_EQ(elbow["index"], 2);
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(elbow["region"]["lo"][k].get<double>(), elbow["region"]["hi"][k].get<double>());
  // One row of 60-pixel panels, or two.
  const int one_row = read_image(folder / "none.png").height;
  EXPECT_GT(read_image(folder / "auto.png").height, one_row + 60);
  EXPECT_EQ(read_image(folder / "elbow.png").height, read_image(folder / "auto.png").height);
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
