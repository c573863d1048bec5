// Normal maps as a user sees them, on the built-in `arm --bumps`: they change the shading, and
// only where they should (--no-normal-maps, --normal-map-transform, --mapped); `stats` measures
// the normal-mapped normals; bad options exit 2 before writing.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "renderer/images/image_output.h"
#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;

// The view these figures were measured from (the default facing would frame the arm anew).
const std::string kArm = " --scene arm --resolution 24 --size 96x72 --spp 1 --azimuth 30 ";

// Renders and returns the image (the test fails when the command does).
Image render(const fs::path& folder, const std::string& name, const std::string& arguments) {
  const fs::path out = folder / (name + ".png");
  const test::CliRun run = test::run_skinray("render" + kArm + arguments + " -o " + out.string());
  EXPECT_EQ(run.exit_code, 0) << arguments << "\n" << run.all();
  return run.exit_code == 0 ? read_image(out) : Image();
}

// The mean absolute channel difference, 0..1.
double mean_difference(const Image& a, const Image& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  if (a.width != b.width || a.height != b.height || a.pixels.empty()) return -1.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) sum += std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c]));
  return sum / (3.0 * double(a.pixels.size()));
}

TEST(NormalMapsCli, BumpsChangeTheShadingAndSwitchOff) {
  const fs::path folder = test::fresh_test_folder();
  const Image plain = render(folder, "plain", "--method exact");
  const Image bumps = render(folder, "bumps", "--bumps --method exact");
  const Image off = render(folder, "off", "--bumps --method exact --no-normal-maps");
  // The bumps move highlights all over the arm (the mean is over the background too).
  EXPECT_GT(mean_difference(plain, bumps), 0.002);
  // Without its map the bumpy arm is the smooth arm (the same surface; the seam copies only
  // round differently).
  EXPECT_LT(mean_difference(plain, off), 0.001);
}

// --normal-map-transform tbn changes exact's shading where the arm bends, and nothing else.
TEST(NormalMapsCli, TransformChangesExactOnly) {
  const fs::path folder = test::fresh_test_folder();
  const Image exact = render(folder, "exact", "--bumps --method exact");
  const Image exact_tbn =
      render(folder, "exact_tbn", "--bumps --method exact --normal-map-transform tbn");
  const Image eq2 = render(folder, "eq2", "--bumps --method eq2");
  const Image eq2_tbn =
      render(folder, "eq2_tbn", "--bumps --method eq2 --normal-map-transform tbn");
  EXPECT_GT(mean_difference(exact, exact_tbn), 1e-4);
  EXPECT_EQ(mean_difference(eq2, eq2_tbn), 0.0);
  // In the rest pose J is the identity: the frame alone is right, and both transforms agree.
  const Image rest = render(folder, "rest", "--bumps --method exact --time 0");
  const Image rest_tbn =
      render(folder, "rest_tbn", "--bumps --method exact --time 0 --normal-map-transform tbn");
  EXPECT_LT(mean_difference(rest, rest_tbn), 1e-5);
}

TEST(NormalMapsCli, MappedErrorViewsMeasureTheMappedNormals) {
  const fs::path folder = test::fresh_test_folder();
  const Image skinned =
      render(folder, "skinned", "--bumps --method eq2 --view error --error-max 20");
  const Image mapped =
      render(folder, "mapped", "--bumps --method eq2 --view error --error-max 20 --mapped");
  const Image smooth = render(folder, "smooth", "--method eq2 --view error --error-max 20");
  // Without --mapped the error view compares the skinned normals, which the map does not touch.
  EXPECT_LT(mean_difference(skinned, smooth), 0.001);
  EXPECT_GT(mean_difference(skinned, mapped), 1e-4);
  // exact against itself is zero everywhere, mapped or not: the background and the colour
  // map's bottom only.
  const Image zero =
      render(folder, "zero", "--bumps --method exact --view error --error-max 20 --mapped");
  const Image zero_plain =
      render(folder, "zero_plain", "--method exact --view error --error-max 20");
  EXPECT_EQ(mean_difference(zero, zero_plain), 0.0);
}

TEST(NormalMapsCli, StatsMeasuresTheMappedNormals) {
  const test::CliRun run = test::run_skinray("stats --json --scene arm --bumps --resolution 24");
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::json doc = nlohmann::json::parse(run.out);
  ASSERT_TRUE(doc.contains("mapped")) << run.out;
  const nlohmann::json& mapped = doc["mapped"];
  EXPECT_EQ(mapped["vertices"], doc["tangents"]["vertices"]);
  EXPECT_EQ(mapped["parts"], 1);
  EXPECT_EQ(mapped["exact"]["vs_exact"]["max_deg"].get<double>(), 0.0);
  for (const char* m : {"eq2", "eq3", "blended", "recomputed"}) {
    const double mean = mapped[m]["vs_exact"]["mean_deg"].get<double>();
    EXPECT_GT(mean, 0.01) << m;
    // A wrong frame turns the map's detail: at the elbow the mapped normal is off by about as
    // much as the skinned one (the map tilts it by under 10 degrees).
    EXPECT_GT(mapped[m]["vs_exact"]["max_deg"].get<double>(),
              0.5 * doc["methods"][m]["vs_exact"]["max_deg"].get<double>())
        << m;
  }
  const test::CliRun text = test::run_skinray("stats --scene arm --bumps --resolution 24");
  ASSERT_EQ(text.exit_code, 0) << text.all();
  EXPECT_NE(text.out.find("Normal-mapped normal angle to exact's"), std::string::npos) << text.out;
  // Without a normal map there is no such table.
  const test::CliRun smooth = test::run_skinray("stats --json --scene arm --resolution 24");
  ASSERT_EQ(smooth.exit_code, 0) << smooth.all();
  EXPECT_FALSE(nlohmann::json::parse(smooth.out).contains("mapped"));
}

TEST(NormalMapsCli, BadNormalMapOptionsExitTwoBeforeWriting) {
  const fs::path folder = test::fresh_test_folder();
  const fs::path model = folder / "model.gltf";
  const std::vector<std::string> cases = {
      "render --scene arm --bumps --normal-map-transform cofactor -o " +
          (folder / "a.png").string(),
      "render " + model.string() + " --bumps -o " + (folder / "b.png").string(),
  };
  {
    std::FILE* f = std::fopen(model.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("{\"asset\": {\"version\": \"2.0\"}}", f);
    std::fclose(f);
  }
  for (const std::string& arguments : cases) {
    const test::CliRun run = test::run_skinray(arguments);
    EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.all();
  }
  EXPECT_EQ(test::files_in(folder), (std::vector<std::string>{"model.gltf"}));
}

}  // namespace
}  // namespace skinray
