// --reference exact|recomputed|limit and --rest-normals authored|limit end to end (issue 14):
// stats' vs_limit block (the library's numbers, in-process), compare's and render's error panels
// against the reference, the report's limit table and chart, DQS, and the refusals.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/builtin_characters.h"
#include "scenes/limit_surface.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"
#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::run_skinray;

nlohmann::ordered_json stats_json(const std::string& arguments) {
  // At the showcase (most bent) time, where library_stats poses the arm.
  const CliRun run =
      run_skinray("stats --scene arm --resolution 16 --time bent --json " + arguments);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return nlohmann::ordered_json::parse(run.out);
}

// The library's statistics of the arm at its showcase time, with the limit reference.
CharacterErrorStats library_stats(RestNormals rest_normals, SkinningModel skinning) {
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared =
      prepare_character_with_limit(arm, PrepareOptions{}, rest_normals);
  std::vector<NormalMethod> methods(skinning_methods(skinning).begin(),
                                    skinning_methods(skinning).end());
  methods.push_back(NormalMethod::kLimit);
  const PosedCharacter posed =
      pose_at(prepared, 0, arm.showcase_time.value(), methods, {}, skinning);
  return character_error_stats(prepared, posed, skinning_methods(skinning));
}

TEST(ReferenceCli, StatsJsonHasVsLimitWithTheSameKeysAndTheLibrarysNumbers) {
  const nlohmann::ordered_json plain = stats_json("");
  EXPECT_FALSE(plain.at("methods").at("eq2").contains("vs_limit"));
  EXPECT_FALSE(plain.contains("limit_surface"));
  EXPECT_EQ(plain.at("rest_normals"), "authored");

  const nlohmann::ordered_json doc = stats_json("--reference limit");
  EXPECT_EQ(doc.at("rest_normals"), "limit");
  EXPECT_EQ(doc.at("limit_surface").at("scheme"), "loop");
  EXPECT_EQ(doc.at("limit_surface").at("excluded"), 0);
  const CharacterErrorStats stats = library_stats(RestNormals::kLimit, SkinningModel::kLinearBlend);
  for (const auto& [name, entry] : doc.at("methods").items()) {
    const nlohmann::ordered_json& vs_limit = entry.at("vs_limit");
    std::vector<std::string> keys, expected;
    for (const auto& [key, value] : vs_limit.items()) keys.push_back(key);
    for (const auto& [key, value] : entry.at("vs_exact").items()) expected.push_back(key);
    EXPECT_EQ(keys, expected) << name;
    const NormalMethod m = *parse_method(name);
    EXPECT_NEAR(vs_limit.at("mean_deg").get<double>(), stats.vs_limit[method_index(m)].mean_deg,
                1e-9)
        << name;
    EXPECT_NEAR(vs_limit.at("p95_deg").get<double>(), stats.vs_limit[method_index(m)].p95_deg, 1e-9)
        << name;
  }
  // Against the smooth truth, exact is closer than eq2.
  EXPECT_LT(doc["methods"]["exact"]["vs_limit"]["mean_deg"].get<double>(),
            doc["methods"]["eq2"]["vs_limit"]["mean_deg"].get<double>() / 5);

  // --rest-normals authored keeps the file's normals: exact is no longer the reference at rest,
  // and the numbers are the library's with those normals.
  const nlohmann::ordered_json authored = stats_json("--reference limit --rest-normals authored");
  EXPECT_EQ(authored.at("rest_normals"), "authored");
  const CharacterErrorStats authored_stats =
      library_stats(RestNormals::kAuthored, SkinningModel::kLinearBlend);
  EXPECT_NEAR(authored["methods"]["exact"]["vs_limit"]["mean_deg"].get<double>(),
              authored_stats.vs_limit[method_index(NormalMethod::kExact)].mean_deg, 1e-9);
  EXPECT_NE(authored["methods"]["exact"]["vs_limit"]["mean_deg"].get<double>(),
            doc["methods"]["exact"]["vs_limit"]["mean_deg"].get<double>());
}

TEST(ReferenceCli, PerJointStatisticsHaveVsLimitToo) {
  const nlohmann::ordered_json doc = stats_json("--reference limit --by-joint");
  std::size_t counted = 0;
  for (const auto& joint : doc.at("joints")) {
    const nlohmann::ordered_json& eq2 = joint.at("methods").at("eq2");
    ASSERT_TRUE(eq2.contains("vs_limit")) << joint.at("name");
    counted += eq2.at("vs_limit").at("count").get<std::size_t>();
  }
  // Every vertex is in one joint's region, none is left out on the smooth arm.
  EXPECT_EQ(counted, doc.at("vertices").get<std::size_t>());
  EXPECT_EQ(counted, doc["methods"]["eq2"]["vs_limit"]["count"].get<std::size_t>());
}

TEST(ReferenceCli, RestNormalsLimitAloneSaysSoAndReportsVsLimit) {
  const nlohmann::ordered_json doc = stats_json("--rest-normals limit");
  EXPECT_EQ(doc.at("rest_normals"), "limit");
  EXPECT_TRUE(doc.at("methods").at("exact").contains("vs_limit"));
  // With the limit's rest normals exact starts where the reference does, and stays close.
  EXPECT_LT(doc["methods"]["exact"]["vs_limit"]["mean_deg"].get<double>(), 0.1);
}

TEST(ReferenceCli, StatsUnderDqsPosesTheLimitByDqs) {
  const nlohmann::ordered_json doc = stats_json("--reference limit --skinning dqs");
  EXPECT_EQ(doc.at("skinning"), "dqs");
  const CharacterErrorStats stats =
      library_stats(RestNormals::kLimit, SkinningModel::kDualQuaternion);
  for (const char* name : {"exact", "rotation"})
    EXPECT_NEAR(doc["methods"][name]["vs_limit"]["mean_deg"].get<double>(),
                stats.vs_limit[method_index(*parse_method(name))].mean_deg, 1e-9)
        << name;
  // The DQS limit is not the LBS one: their exact normals differ by the models' shapes.
  const nlohmann::ordered_json lbs = stats_json("--reference limit");
  EXPECT_NE(doc["methods"]["exact"]["vs_limit"]["mean_deg"].get<double>(),
            lbs["methods"]["exact"]["vs_limit"]["mean_deg"].get<double>());
}

TEST(ReferenceCli, StatsTableShowsTheLimitTable) {
  const CliRun run = run_skinray("stats --scene arm --resolution 16 --reference limit");
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("Angle to the posed limit surface, degrees"), std::string::npos);
  EXPECT_NE(run.out.find("excluded    0 vertices from vs limit"), std::string::npos) << run.out;
}

TEST(ReferenceCli, CompareAddsExactsErrorPanelAgainstTheLimit) {
  const fs::path dir = test::fresh_test_folder();
  const std::string common = "compare --scene arm --resolution 16 --size 80x60 --spp 1 ";
  const CliRun plain = run_skinray(common + "--focus none -o " + (dir / "plain.png").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.all();
  const CliRun limit =
      run_skinray(common + "--focus none --reference limit -o " + (dir / "limit.png").string());
  ASSERT_EQ(limit.exit_code, 0) << limit.all();
  EXPECT_NE(limit.out.find("exact      vs limit"), std::string::npos) << limit.out;
  const auto plain_doc = nlohmann::ordered_json::parse(test::read_file(dir / "plain.json"));
  const auto doc = nlohmann::ordered_json::parse(test::read_file(dir / "limit.json"));
  const nlohmann::ordered_json& panels = doc.at("render").at("error_panels");
  ASSERT_EQ(panels.size(), plain_doc.at("render").at("error_panels").size() + 1);
  EXPECT_EQ(panels[0].at("method"), "exact");
  EXPECT_EQ(panels[1].at("method"), "eq2");
  for (const auto& panel : panels) EXPECT_EQ(panel.at("reference"), "limit");
  EXPECT_EQ(plain_doc["render"]["error_panels"][0]["reference"], "exact");
  // Exact's pixels are closer to the limit than eq2's.
  EXPECT_LT(panels[0].at("pixel_mean_deg").get<double>(),
            panels[1].at("pixel_mean_deg").get<double>());
  EXPECT_GT(panels[0].at("pixel_max_deg").get<double>(), 0.0);
  EXPECT_TRUE(doc.at("methods").at("eq2").contains("vs_limit"));

  // Several skinnings are each measured against their own exact: refused, nothing written.
  const CliRun both = run_skinray(common + "--skinning lbs,dqs --reference limit -o " +
                                  (dir / "both.png").string());
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("--reference"), std::string::npos) << both.err;
  EXPECT_FALSE(fs::exists(dir / "both.png"));
  EXPECT_FALSE(fs::exists(dir / "both.json"));
}

TEST(ReferenceCli, RenderErrorViewAgainstEachReference) {
  const fs::path dir = test::fresh_test_folder();
  const std::string common =
      "render --scene arm --resolution 16 --size 80x60 --spp 1 --view error --method exact ";
  const CliRun exact = run_skinray(common + "-o " + (dir / "exact.png").string());
  ASSERT_EQ(exact.exit_code, 0) << exact.all();
  EXPECT_NE(exact.out.find("exact vs exact: max 0.00 deg"), std::string::npos) << exact.out;
  for (const char* reference : {"limit", "recomputed"}) {
    const CliRun run = run_skinray(common + "--reference " + reference + " -o " +
                                   (dir / (std::string(reference) + ".png")).string());
    ASSERT_EQ(run.exit_code, 0) << run.all();
    EXPECT_NE(run.out.find(std::string("exact vs ") + reference + ": max"), std::string::npos)
        << run.out;
    EXPECT_EQ(run.out.find("max 0.00 deg"), std::string::npos) << run.out;
    EXPECT_TRUE(fs::exists(dir / (std::string(reference) + ".png")));
  }
}

TEST(ReferenceCli, ReportHasTheLimitTableAndChart) {
  const fs::path dir = test::fresh_test_folder();
  const CliRun run = run_skinray(
      "report --scene arm --resolution 16 --spp 1 --size 64x48 --turntable-frames 0 "
      "--reference limit -o " +
      (dir / "report").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_TRUE(fs::exists(dir / "report" / "errors_vs_limit.svg"));
  const std::string html = test::read_file(dir / "report" / "index.html");
  EXPECT_NE(html.find("vs limit: mean"), std::string::npos);
  EXPECT_NE(html.find("errors_vs_limit.svg"), std::string::npos);
  EXPECT_NE(html.find("skinray stats --json --by-joint --over-time 32 --reference limit)"),
            std::string::npos);
  const auto stats = nlohmann::ordered_json::parse(test::read_file(dir / "report" / "stats.json"));
  EXPECT_TRUE(stats.at("methods").at("exact").contains("vs_limit"));
  const auto still =
      nlohmann::ordered_json::parse(test::read_file(dir / "report" / "compare.json"));
  EXPECT_EQ(still.at("render").at("error_panels").at(0).at("reference"), "limit");
}

TEST(ReferenceCli, BadValuesExit2NamingTheChoicesWithNoOutput) {
  const fs::path dir = test::fresh_test_folder();
  const CliRun bad =
      run_skinray("compare --scene arm --reference smooth -o " + (dir / "x.png").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--reference smooth: unknown reference (one of exact, recomputed, limit)"),
            std::string::npos)
      << bad.err;
  const CliRun rest = run_skinray("stats --scene arm --rest-normals file");
  EXPECT_EQ(rest.exit_code, 2);
  EXPECT_NE(rest.err.find("--rest-normals file"), std::string::npos) << rest.err;
  EXPECT_TRUE(test::files_in(dir).empty());
  const CliRun creases = run_skinray("stats --scene arm --no-limit-creases");
  EXPECT_EQ(creases.exit_code, 2);
  EXPECT_NE(creases.err.find("--no-limit-creases: there is no limit surface"), std::string::npos)
      << creases.err;
  // "limit" is a reference, not a method.
  const CliRun method =
      run_skinray("render --scene arm --method limit -o " + (dir / "y.png").string());
  EXPECT_EQ(method.exit_code, 2);
  EXPECT_NE(method.err.find("unknown method"), std::string::npos) << method.err;
  EXPECT_TRUE(test::files_in(dir).empty());
}

TEST(ReferenceCli, CheckSpecTakesTheReferencePerCase) {
  const fs::path dir = test::fresh_test_folder();
  const auto write_spec = [&](const std::string& cases) {
    std::ofstream(dir / "spec.json") << R"({"defaults": {"size": "40x30", "spp": 1, "scene": "arm"},
              "cases": [)" + cases + "]}";
  };
  write_spec(R"({"name": "plain", "method": "eq2", "view": "error"},
                {"name": "limit", "method": "eq2", "view": "error", "reference": "limit"})");
  const CliRun update = run_skinray("check " + (dir / "spec.json").string() + " --update --out " +
                                    (dir / "out").string());
  ASSERT_EQ(update.exit_code, 0) << update.all();
  // Against the limit, eq2's error image is not the one against exact.
  EXPECT_NE(test::read_file(dir / "plain.png"), test::read_file(dir / "limit.png"));

  write_spec(R"({"name": "bad", "reference": "smooth"})");
  const CliRun bad = run_skinray("check " + (dir / "spec.json").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("case 'bad'"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("unknown reference"), std::string::npos) << bad.err;

  write_spec(R"({"name": "rows", "view": "compare", "skinning": ["lbs", "dqs"],
                 "reference": "limit"})");
  const CliRun rows = run_skinray("check " + (dir / "spec.json").string());
  EXPECT_EQ(rows.exit_code, 2);
  EXPECT_NE(rows.err.find("take one skinning model"), std::string::npos) << rows.err;
}

}  // namespace
}  // namespace skinray
