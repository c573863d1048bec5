// `skinray stats` end to end: the JSON keys the issue fixes, values that agree with the library
// computed in-process, the table, and exit code 2 on bad options.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"
#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

struct StatsResult {
  int exit_code = -1;
  std::string out;
};

// Runs skinray with `arguments`; `out` is stdout (with stderr appended when `with_stderr`).
StatsResult run_skinray(const std::string& arguments, bool with_stderr = false) {
  const test::CliRun run = test::run_skinray(arguments);
  return {run.exit_code, with_stderr ? run.all() : run.out};
}

nlohmann::ordered_json stats_json(const std::string& arguments) {
  // At the most bent pose, where the oracles below pose the built-ins.
  const StatsResult run = run_skinray("stats " + arguments + " --time bent --json");
  EXPECT_EQ(run.exit_code, 0) << arguments;
  return nlohmann::ordered_json::parse(run.out);
}

TEST(StatsCli, JsonHasTheStableKeysAndTheLibrarysNumbers) {
  const nlohmann::ordered_json doc = stats_json("--scene arm --resolution 16");
  EXPECT_EQ(doc.at("scene"), "arm");
  EXPECT_EQ(doc.at("vertices"), 626);  // 16 (2*16 + 2*4 - 1) + 2, see builtin_characters_test
  EXPECT_DOUBLE_EQ(doc.at("time").get<double>(), 1.0);  // the most bent pose
  EXPECT_TRUE(doc.at("dropped_gradient").contains("vertices"));
  EXPECT_TRUE(doc.at("dropped_gradient").contains("max"));
  EXPECT_TRUE(doc.at("dropped_gradient").contains("sum"));

  // Oracle: the same pipeline in-process.
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const PosedCharacter posed =
      pose_character(prepared, sample_frame_pose(arm, 0, 1.0), kLinearBlendMethods);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, kLinearBlendMethods);

  const std::vector<std::string> expected_order = {"exact", "eq2", "eq3", "blended", "recomputed"};
  std::vector<std::string> order;
  for (const auto& [name, value] : doc.at("methods").items()) order.push_back(name);
  EXPECT_EQ(order, expected_order);
  for (NormalMethod method : kLinearBlendMethods) {
    const std::string name(method_name(method));
    SCOPED_TRACE(name);
    const int i = method_index(method);
    EXPECT_EQ(doc.at("fallbacks").at(name), posed.fallback_vertices[i]);
    for (const auto& [reference, expected] : {std::pair{"vs_exact", stats.vs_exact[i]},
                                              std::pair{"vs_recomputed", stats.vs_recomputed[i]}}) {
      const nlohmann::ordered_json& s = doc.at("methods").at(name).at(reference);
      EXPECT_NEAR(s.at("mean_deg").get<double>(), expected.mean_deg, 1e-9);
      EXPECT_NEAR(s.at("rms_deg").get<double>(), expected.rms_deg, 1e-9);
      EXPECT_NEAR(s.at("p95_deg").get<double>(), expected.p95_deg, 1e-9);
      EXPECT_NEAR(s.at("max_deg").get<double>(), expected.max_deg, 1e-9);
      EXPECT_NEAR(s.at("over5").get<double>(), expected.over5, 1e-12);
      EXPECT_NEAR(s.at("over15").get<double>(), expected.over15, 1e-12);
      EXPECT_NEAR(s.at("over30").get<double>(), expected.over30, 1e-12);
      EXPECT_NEAR(s.at("over90").get<double>(), expected.over90, 1e-12);
    }
  }
  // What the numbers must say on the bent arm.
  const nlohmann::ordered_json& m = doc.at("methods");
  EXPECT_EQ(m.at("exact").at("vs_exact").at("max_deg").get<double>(), 0.0);
  EXPECT_EQ(m.at("recomputed").at("vs_recomputed").at("max_deg").get<double>(), 0.0);
  EXPECT_LT(m.at("exact").at("vs_recomputed").at("mean_deg").get<double>(), 1.0);
  EXPECT_GT(m.at("eq2").at("vs_exact").at("mean_deg").get<double>(), 2.0);
}

TEST(StatsCli, ScaleSeparatesEq2FromEq3) {
  const nlohmann::ordered_json doc = stats_json("--scene scale --resolution 24");
  EXPECT_EQ(doc.at("scene"), "scale");
  const double eq2 = doc["methods"]["eq2"]["vs_exact"]["mean_deg"].get<double>();
  const double eq3 = doc["methods"]["eq3"]["vs_exact"]["mean_deg"].get<double>();
  const double blended = doc["methods"]["blended"]["vs_exact"]["mean_deg"].get<double>();
  EXPECT_GT(std::abs(eq2 - eq3), 0.01);
  EXPECT_GT(std::abs(eq3 - blended), 1.0);  // non-uniform scale: eq3 is not the blended matrix
}

TEST(StatsCli, TableListsEveryMethodForBothReferences) {
  const StatsResult run = run_skinray("stats --resolution 16 --time 0.5");
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("Angle to exact"), std::string::npos);
  EXPECT_NE(run.out.find("Angle to recomputed"), std::string::npos);
  EXPECT_NE(run.out.find("time 0.5000 s"), std::string::npos);
  // One row per method; eq3 and blended agree on the arm (no bone scales): one row for both.
  for (const char* name : {"exact", "eq2", "eq3 = blended", "recomputed"})
    EXPECT_NE(run.out.find(std::string("\n  ") + name + " "), std::string::npos) << name;
  EXPECT_NE(run.out.find("eq3 = blended here: no bone scales"), std::string::npos) << run.out;
}

TEST(StatsCli, HelpDescribesEveryOption) {
  const StatsResult run = run_skinray("stats --help");
  ASSERT_EQ(run.exit_code, 0);
  for (const char* option : {"MODEL", "--scene", "--anim", "--time", "--resolution", "--json"})
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
}

TEST(StatsCli, BadOptionsExitWithCode2AndAClearMessage) {
  // Each bad option, and a word the message must contain.
  const std::pair<const char*, const char*> cases[] = {
      {"--scene leg", "arm, twist, scale, arms, arms-back, rigid"},
      {"--resolution 2", "--resolution"},
      {"--resolution abc", "abc"},
      {"--time nan", "finite"},
      {"--time 7", "outside animation 'bend' (0 to 2 s)"},
      {"--anim walk", "walk"},
      {"--bogus", "--bogus"},
      {"/nonexistent/model.glb", "/nonexistent/model.glb"}};
  for (const auto& [arguments, message] : cases) {
    const StatsResult run = run_skinray(std::string("stats ") + arguments, true);
    EXPECT_EQ(run.exit_code, 2) << arguments;
    EXPECT_NE(run.out.find(message), std::string::npos) << arguments << ": " << run.out;
    EXPECT_EQ(run.out.find("Angle to"), std::string::npos) << arguments << ": no table";
  }
}

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);  // bytes in this group
    uint32_t chunk = 0;
    for (std::size_t k = 0; k < 3; ++k) chunk = chunk << 8 | (k < n ? bytes[i + k] : 0);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kDigits[chunk >> (18 - 6 * k) & 63] : '=';
  }
  return out;
}

// A one-triangle glTF without NORMAL whose node moves from 0.5 s to 2 s.
std::filesystem::path write_flat_triangle_gltf() {
  const float floats[] = {0,    0,    0, 1, 0, 0, 0, 1, 0,  // POSITION
                          0.5f, 2.0f,                       // key times
                          0,    0,    0, 0, 0, 1};          // translations
  std::vector<unsigned char> bytes(sizeof floats);
  std::memcpy(bytes.data(), floats, sizeof floats);
  const std::string json = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"name": "tri", "mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "buffers": [{"byteLength": 68, "uri": "data:application/octet-stream;base64,)" +
                           base64(bytes) + R"("}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                  {"buffer": 0, "byteOffset": 36, "byteLength": 8},
                  {"buffer": 0, "byteOffset": 44, "byteLength": 24}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5126, "count": 2, "type": "SCALAR",
                 "min": [0.5], "max": [2.0]},
                {"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC3"}],
  "animations": [{"name": "lift", "samplers": [{"input": 1, "output": 2}],
                  "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]})";
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("skinray_flat_triangle_" + std::to_string(::getpid()) + ".gltf");
  std::ofstream(path) << json;
  return path;
}

TEST(InfoCli, AnimationWithKeysFromLaterPrintsItsLengthAndFirstKey) {
  // glTF: the clip runs from 0 (its first pose held until 0.5 s) to 2 s.
  const std::filesystem::path file = write_flat_triangle_gltf();
  const StatsResult run = run_skinray("info " + file.string());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(
      run.out.find("lift" + std::string(23, ' ') + "2.000 s  (1 channels, first key at 0.500 s)"),
      std::string::npos)
      << run.out;
  std::filesystem::remove(file);
}

TEST(InfoCli, PrimitiveWithoutNormalIsFlatShadedUnlessAskedToSmooth) {
  const std::filesystem::path file = write_flat_triangle_gltf();
  const StatsResult flat = run_skinray("info " + file.string());
  ASSERT_EQ(flat.exit_code, 0) << flat.out;
  EXPECT_NE(flat.out.find("no NORMAL: flat shaded (glTF 2.0)"), std::string::npos) << flat.out;
  EXPECT_NE(flat.out.find("flat shading: 1 primitive(s) without NORMAL"), std::string::npos);
  const StatsResult smooth = run_skinray("info --smooth-missing-normals " + file.string());
  ASSERT_EQ(smooth.exit_code, 0) << smooth.out;
  EXPECT_NE(smooth.out.find("no NORMAL: smoothed (--smooth-missing-normals)"), std::string::npos)
      << smooth.out;
  EXPECT_EQ(smooth.out.find("flat shaded"), std::string::npos);
  // A built-in (procedural, no normals by design) is neither.
  const StatsResult builtin = run_skinray("info --scene arm --resolution 16");
  EXPECT_EQ(builtin.out.find("no NORMAL"), std::string::npos);
  std::filesystem::remove(file);
}

TEST(StatsCli, FlatShadedVerticesAreLeftOutAndCounted) {
  const std::filesystem::path file = write_flat_triangle_gltf();
  const nlohmann::ordered_json flat = stats_json(file.string());
  EXPECT_EQ(flat.at("vertices"), 3);
  EXPECT_EQ(flat.at("flat_shaded_parts"), 1);
  EXPECT_EQ(flat.at("flat_shaded_vertices"), 3);
  EXPECT_EQ(flat.at("smooth_missing_normals"), false);
  EXPECT_EQ(flat.at("excluded_from_recomputed"), 0);
  for (const auto& [name, method] : flat.at("methods").items())
    EXPECT_EQ(method.at("vs_exact").at("count"), 0) << name;
  const nlohmann::ordered_json smooth = stats_json("--smooth-missing-normals " + file.string());
  EXPECT_EQ(smooth.at("flat_shaded_vertices"), 0);
  EXPECT_EQ(smooth.at("smooth_missing_normals"), true);
  for (const auto& [name, method] : smooth.at("methods").items())
    EXPECT_EQ(method.at("vs_exact").at("count"), 3) << name;
  const StatsResult table = run_skinray("stats " + file.string());
  EXPECT_NE(table.out.find("1 part(s) without NORMAL flat shaded (glTF 2.0): their 3 vertices"),
            std::string::npos)
      << table.out;
  // The existing keys stay.
  for (const char* key :
       {"model", "source", "animation", "time", "vertices", "excluded_from_recomputed", "methods",
        "scene", "fallbacks", "dropped_gradient", "influences_per_vertex"})
    EXPECT_TRUE(flat.contains(key)) << key;
  std::filesystem::remove(file);
}

// KHR_draco_mesh_compression: `stats --json` of the committed Draco variant of the built-in arm
// (tests/data/compressed/) and of its original agree, at the most bent time of both: the same
// vertices, each method's mean and RMS against exact within twice the posed normal's
// quantization (10-bit octahedral normals, 12-bit weights: 0.67 degrees, see
// tests/scenes/gltf_draco_test.cpp); the Draco one warns of nothing.
TEST(StatsCli, DracoVariantOfTheArmHasTheOriginalsStatistics) {
  const std::filesystem::path data =
      std::filesystem::path(SKINRAY_SOURCE_DIR) / "tests/data/compressed";
  std::array<nlohmann::json, 2> stats;
  for (int i = 0; i < 2; ++i) {
    const test::CliRun run = test::run_skinray(
        {"stats", "--json", "--time", "1.0", (data / (i ? "arm.draco.glb" : "arm.gltf")).string()});
    ASSERT_EQ(run.exit_code, 0) << run.all();
    stats[i] = nlohmann::json::parse(run.out);
  }
  EXPECT_TRUE(stats[1]["warnings"].empty()) << stats[1]["warnings"];
  EXPECT_EQ(stats[1]["vertices"], stats[0]["vertices"]);
  EXPECT_EQ(stats[1]["time"], stats[0]["time"]);
  const double tolerance_deg = 0.672;
  for (const char* method : {"eq2", "eq3", "blended", "recomputed"})
    for (const char* key : {"mean_deg", "rms_deg", "p95_deg"}) {
      const double a = stats[0]["methods"][method]["vs_exact"][key];
      const double b = stats[1]["methods"][method]["vs_exact"][key];
      EXPECT_GT(a, 0.0) << method << " " << key;
      EXPECT_NEAR(b, a, tolerance_deg) << method << " " << key;
    }
}

}  // namespace
}  // namespace skinray
