// --time as glTF defines a clip's time, end to end: a clip runs from 0 to its last key, so a time
// before its first key is valid (every channel clamps to that key), as in the CesiumMan-like
// file written here (keys from 0.042 s) and in CesiumMan itself; a time past the end is refused
// with exit code 2, naming the range.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/gltf_loader.h"
#include "tests/cli/cli_runner.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace {

using test::CliRun;
using test::run_skinray;

const std::filesystem::path kModels = SKINRAY_SHARED_MODELS;

// The two-bone model (tests/scenes/gltf_model.h) keyed like CesiumMan, from 1/24 s: the lower
// joint bent 60 degrees about x out of the quad's plane at its first key, straight at 1 s and
// bent 30 degrees at 2 s. Bent, the quad folds across its blended vertex, where the
// approximations differ from exact.
std::filesystem::path write_late_walk(const std::filesystem::path& folder) {
  test::GltfFile file = test::make_two_bone_model();
  const int times =
      file.add_data(std::vector<float>{1.0f / 24.0f, 1.0f, 2.0f}, test::kFloat, "SCALAR");
  const int rotations = file.add_data(
      std::vector<float>{0.5f, 0, 0, 0.8660254f, 0, 0, 0, 1, 0.2588190f, 0, 0, 0.9659258f},
      test::kFloat, "VEC4");
  file.doc["animations"] = {
      {{"name", "walk"},
       {"samplers", {{{"input", times}, {"output", rotations}}}},
       {"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}}}}};
  const std::filesystem::path path = folder / "late_walk.gltf";
  file.write_gltf(path);
  return path;
}

// The first key time of `file`'s first clip, as --time text that parses back to it exactly.
std::string first_key_text(const std::filesystem::path& file) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", load_gltf(file).animations.at(0).first_key_time());
  return text;
}

nlohmann::json stats_json(const std::string& arguments) {
  const CliRun run = run_skinray("stats " + arguments + " --smooth-missing-normals --json");
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return run.exit_code == 0 ? nlohmann::json::parse(run.out) : nlohmann::json();
}

TEST(ClipTimeCli, ATimeBeforeTheFirstKeyPosesAsTheFirstKey) {
  const std::string file = write_late_walk(test::fresh_test_folder()).string();
  const nlohmann::json before = stats_json(file + " --time 0.01");
  ASSERT_FALSE(before.is_null());
  EXPECT_EQ(before.at("time").get<double>(), 0.01);
  EXPECT_EQ(before.at("time_rule"), "given");
  // The channel holds its first key before it: the same statistics as at that key...
  const nlohmann::json at_first_key = stats_json(file + " --time " + first_key_text(file));
  EXPECT_EQ(before.at("methods"), at_first_key.at("methods"));
  // ... where eq2 is off, unlike at 1 s, where the quad is flat again.
  const auto eq2_max = [](const nlohmann::json& doc) {
    return doc.at("methods").at("eq2").at("vs_exact").at("max_deg").get<double>();
  };
  EXPECT_GT(eq2_max(before), 1.0);
  EXPECT_LT(eq2_max(stats_json(file + " --time 1")), 1e-3);
  EXPECT_EQ(stats_json(file + " --time 0").at("time").get<double>(), 0.0);
}

TEST(ClipTimeCli, ATimePastTheEndIsRefusedNamingTheRange) {
  const std::string file = write_late_walk(test::fresh_test_folder()).string();
  const CliRun past = run_skinray("stats " + file + " --time 2.5");
  EXPECT_EQ(past.exit_code, 2);
  EXPECT_NE(past.err.find("--time 2.5 is outside animation 'walk' (0 to 2 s)"), std::string::npos)
      << past.all();
  EXPECT_EQ(past.out, "");
  const CliRun negative = run_skinray("stats " + file + " --time -0.01");
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_NE(negative.err.find("(0 to 2 s)"), std::string::npos) << negative.all();
}

TEST(ClipTimeCli, OverTimeAndInfoCoverTheClipFromZero) {
  const std::string file = write_late_walk(test::fresh_test_folder()).string();
  const nlohmann::json doc = stats_json(file + " --time 1 --over-time 3");
  ASSERT_EQ(doc.at("over_time").size(), 3u);
  EXPECT_EQ(doc.at("over_time")[0].at("time").get<double>(), 0.0);
  EXPECT_EQ(doc.at("over_time")[1].at("time").get<double>(), 1.0);
  EXPECT_EQ(doc.at("over_time")[2].at("time").get<double>(), 2.0);
  const CliRun info = run_skinray("info " + file);
  ASSERT_EQ(info.exit_code, 0) << info.all();
  EXPECT_NE(
      info.out.find("walk" + std::string(23, ' ') + "2.000 s  (1 channels, first key at 0.042 s)"),
      std::string::npos)
      << info.out;
}

TEST(ClipTimeCli, CesiumManTakesATimeBeforeItsFirstKey) {
  const std::filesystem::path cesium = kModels / "CesiumMan.glb";
  if (!std::filesystem::is_regular_file(cesium))
    GTEST_SKIP() << "shared model " << cesium << " is absent (SKINRAY_SHARED_MODELS)";
  // Its keys start at 1/24 s; 0.01 s holds that first pose.
  const CliRun run = run_skinray("stats " + cesium.string() + " --time 0.01 --json");
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::json doc = nlohmann::json::parse(run.out);
  EXPECT_EQ(doc.at("time").get<double>(), 0.01);
  EXPECT_NEAR(load_gltf(cesium).animations.at(0).first_key_time(), 1.0 / 24.0, 1e-6);
  const CliRun at_key =
      run_skinray("stats " + cesium.string() + " --time " + first_key_text(cesium) + " --json");
  ASSERT_EQ(at_key.exit_code, 0) << at_key.all();
  EXPECT_EQ(doc.at("methods"), nlohmann::json::parse(at_key.out).at("methods"));
}

}  // namespace
}  // namespace skinray
