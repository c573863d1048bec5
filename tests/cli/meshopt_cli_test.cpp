// EXT_meshopt_compression end to end: a corrupt compressed buffer is exit 2 naming the file and
// the bufferView, under a 1 GB address space (the budget bounds the work, not the allocator);
// `skinray stats --json` of a committed gltfpack variant agrees with its built-in original.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"
#include "tests/scenes/meshopt_bad_inputs.h"

namespace skinray {
namespace {

class MeshoptCliBadInput : public ::testing::TestWithParam<test::BadInput> {};

TEST_P(MeshoptCliBadInput, ExitsTwoNamingFileAndBufferViewWithinOneGigabyte) {
  const test::BadInput& bad = GetParam();
  const std::filesystem::path dir = test::fresh_test_folder();
  const std::filesystem::path input = dir / bad.file, out = dir / "posed.ply";
  bad.write(input);
  test::CliOptions options;
  options.address_space_limit = std::size_t{1} << 30;
  options.timeout_seconds = 120;  // a failure, not a hang, if the work were unbounded
  const test::CliRun run = test::run_skinray(
      {"pose", input.string(), "--method", "exact", "--out", out.string()}, options);
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.all().find(input.string()), std::string::npos) << run.all();
  EXPECT_NE(run.all().find(bad.problem), std::string::npos) << run.all();
  EXPECT_EQ(run.all().find("internal error"), std::string::npos) << run.all();
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(Files, MeshoptCliBadInput, ::testing::ValuesIn(test::meshopt_bad_inputs()),
                         [](const auto& info) { return info.param.name; });

nlohmann::json stats_json(const std::string& character) {
  const test::CliRun run = test::run_skinray("stats " + character + " --time 1 --json");
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return nlohmann::json::parse(run.out);
}

// gltfpack's 8-bit normals and weights and 14-bit positions (regenerate_meshopt.sh): the
// angle statistics move by about the normals' quantization angle, 1/127 rad (0.45 degrees),
// for each of the two normals an error compares, plus what 8-bit weights do to the exact
// method's weight gradients on the arm's 16-segment mesh.
TEST(MeshoptCli, StatsOfTheGltfpackArmAgreeWithTheBuiltin) {
  const nlohmann::json builtin = stats_json("--scene arm --resolution 16");
  const nlohmann::json variant = stats_json(std::string(SKINRAY_SOURCE_DIR) +
                                            "/tests/data/compressed/meshopt_arm_gltfpack.glb");
  EXPECT_EQ(variant.at("vertices"), builtin.at("vertices"));
  const double normal_deg = 180.0 / M_PI / 127.0;
  double worst_mean = 0, worst_max = 0;
  for (const auto& [name, method] : builtin.at("methods").items()) {
    if (name == "exact") continue;
    for (const char* reference : {"vs_exact", "vs_recomputed"}) {
      SCOPED_TRACE(name + " " + reference);
      const nlohmann::json& a = method.at(reference);
      const nlohmann::json& b = variant.at("methods").at(name).at(reference);
      const double mean = std::abs(a.at("mean_deg").get<double>() - b.at("mean_deg").get<double>());
      const double max = std::abs(a.at("max_deg").get<double>() - b.at("max_deg").get<double>());
      worst_mean = std::max(worst_mean, mean), worst_max = std::max(worst_max, max);
      EXPECT_LE(mean, 2 * normal_deg);
      EXPECT_LE(std::abs(a.at("rms_deg").get<double>() - b.at("rms_deg").get<double>()),
                2 * normal_deg);
      EXPECT_LE(max, 4 * normal_deg);
    }
  }
  std::printf("stats: mean_deg off by at most %.3g, max_deg by %.3g (normal step %.3g deg)\n",
              worst_mean, worst_max, normal_deg);
}

}  // namespace
}  // namespace skinray
