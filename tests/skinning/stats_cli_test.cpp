// `skinray stats` end to end: the JSON keys the issue fixes, values that agree with the library
// computed in-process, the table, and exit code 2 on bad options.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

const std::string kSkinray = std::string(SKINRAY_BINARY_DIR) + "/renderer/cli/skinray";

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

// Runs skinray with `arguments`; `out` is stdout (with stderr appended when `with_stderr`).
CommandResult run_skinray(const std::string& arguments, bool with_stderr = false) {
  CommandResult run;
  const std::string redirect = with_stderr ? " 2>&1" : " 2>/dev/null";
  FILE* pipe = popen((kSkinray + " " + arguments + redirect).c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buffer;
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;)
    run.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

nlohmann::ordered_json stats_json(const std::string& arguments) {
  const CommandResult run = run_skinray("stats " + arguments + " --json");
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
      pose_character(prepared, sample_frame_pose(arm, 0, 1.0), kAllMethods);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, kAllMethods);

  const std::vector<std::string> expected_order = {"exact", "eq2", "eq3", "blended", "recomputed"};
  std::vector<std::string> order;
  for (const auto& [name, value] : doc.at("methods").items()) order.push_back(name);
  EXPECT_EQ(order, expected_order);
  for (NormalMethod method : kAllMethods) {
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
  const CommandResult run = run_skinray("stats --resolution 16 --time 0.5");
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("Angle to exact"), std::string::npos);
  EXPECT_NE(run.out.find("Angle to recomputed"), std::string::npos);
  EXPECT_NE(run.out.find("time 0.5000 s"), std::string::npos);
  for (const char* name : {"exact", "eq2", "eq3", "blended", "recomputed"})
    EXPECT_NE(run.out.find(std::string("\n  ") + name + " "), std::string::npos) << name;
}

TEST(StatsCli, HelpDescribesEveryOption) {
  const CommandResult run = run_skinray("stats --help");
  ASSERT_EQ(run.exit_code, 0);
  for (const char* option : {"MODEL", "--scene", "--anim", "--time", "--resolution", "--json"})
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
}

TEST(StatsCli, BadOptionsExitWithCode2AndAClearMessage) {
  // Each bad option, and a word the message must contain.
  const std::pair<const char*, const char*> cases[] = {
      {"--scene leg", "arm, twist, scale"},
      {"--resolution 2", "--resolution"},
      {"--resolution abc", "abc"},
      {"--time nan", "finite"},
      {"--time 7", "outside animation 'bend' (0 to 2 s)"},
      {"--anim walk", "walk"},
      {"--bogus", "--bogus"},
      {"/nonexistent/model.glb", "/nonexistent/model.glb"}};
  for (const auto& [arguments, message] : cases) {
    const CommandResult run = run_skinray(std::string("stats ") + arguments, true);
    EXPECT_EQ(run.exit_code, 2) << arguments;
    EXPECT_NE(run.out.find(message), std::string::npos) << arguments << ": " << run.out;
    EXPECT_EQ(run.out.find("Angle to"), std::string::npos) << arguments << ": no table";
  }
}

}  // namespace
}  // namespace skinray
