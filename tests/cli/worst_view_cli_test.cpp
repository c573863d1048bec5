// The default still and statistics as a user gets them: the time chosen by --time worst|bent|S
// (time_rule in the JSON), the facing and why, the close-up's candidates, the rigid skin's and
// eq3 = blended's notes, flipped normals counted and located.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

using nlohmann::json;

json compare_json(const std::string& arguments, const std::filesystem::path& folder) {
  const CliRun run = run_skinray("compare " + arguments + " --size 200x150 --spp 1 -o " +
                                 (folder / "c.png").string());
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return json::parse(read_file(folder / "c.json"));
}

TEST(WorstViewCli, TheDefaultStillIsAtTheWorstTimeFromTheFrontOnTheWorstJoint) {
  const auto folder = fresh_test_folder();
  const json doc = compare_json("--scene arms", folder);
  EXPECT_EQ(doc.at("time_rule"), "worst");
  EXPECT_NEAR(doc.at("time").get<double>(), 1.0, 1.0 / 63.0);  // the bend's end, by construction
  const json& render = doc.at("render");
  EXPECT_EQ(render.at("facing").at("rule"), "auto");
  EXPECT_EQ(render.at("facing").at("side"), "front");
  EXPECT_NE(render.at("facing").at("why").get<std::string>().find("front"), std::string::npos);
  const json& focus = render.at("focus");
  const json& candidates = focus.at("candidates");
  ASSERT_GE(candidates.size(), 4u);
  for (std::size_t c = 1; c < candidates.size(); ++c)
    EXPECT_LE(candidates[c].at("visible_error").get<double>(),
              candidates[c - 1].at("visible_error").get<double>());
  for (const char* key : {"joint", "visible_error", "pixels_over_5", "pixels_over_15"})
    EXPECT_TRUE(candidates[0].contains(key)) << key;
  EXPECT_EQ(focus.at("joint"), candidates[0].at("joint"));
  const std::string joint = focus.at("joint");
  EXPECT_TRUE(joint == "left_shoulder" || joint == "left_elbow") << joint;
  EXPECT_EQ(focus.at("visible_error"), candidates[0].at("visible_error"));
  // The statistics keep every method's keys, over90 among them.
  EXPECT_TRUE(doc.at("methods").at("eq2").at("vs_exact").contains("over90"));
  EXPECT_TRUE(render.at("error_panels").at(0).contains("pixels_over_90"));
}

TEST(WorstViewCli, TimeRulesAndFacingsAreTheUsersToChoose) {
  const auto folder = fresh_test_folder();
  EXPECT_EQ(compare_json("--scene arms --time bent", folder).at("time_rule"), "bent");
  const json given = compare_json("--scene arms --time 0.25", folder);
  EXPECT_EQ(given.at("time_rule"), "given");
  EXPECT_DOUBLE_EQ(given.at("time").get<double>(), 0.25);
  const json back = compare_json("--scene arms --facing back", folder);
  EXPECT_EQ(back.at("render").at("facing").at("side"), "back");
  EXPECT_NEAR(back.at("render").at("azimuth_deg").get<double>(), 180.0, 1e-3);
  const json azimuth = compare_json("--scene arms --azimuth 30", folder);
  EXPECT_TRUE(azimuth.at("render").at("facing").is_null());
  EXPECT_NEAR(azimuth.at("render").at("azimuth_deg").get<double>(), 30.0, 1e-6);
  // A hidden worst joint turns the view, and the JSON says why.
  const json hidden = compare_json("--scene arms-back", folder);
  EXPECT_NE(hidden.at("render").at("facing").at("side"), "front");
  EXPECT_NE(hidden.at("render").at("facing").at("why").get<std::string>().find("hidden"),
            std::string::npos);

  for (const char* bad :
       {"--time soon", "--time nan", "--time 1e10", "--facing up", "--facing back --azimuth 10"}) {
    const CliRun run = run_skinray(std::string("compare --scene arms ") + bad + " -o " +
                                   (folder / "bad.png").string());
    EXPECT_EQ(run.exit_code, 2) << bad << "\n" << run.all();
  }
  EXPECT_FALSE(std::filesystem::exists(folder / "bad.png"));
}

TEST(WorstViewCli, RigidSkinAndAgreeingMethodsAreSaidOnce) {
  const auto folder = fresh_test_folder();
  const json rigid = compare_json("--scene rigid", folder);
  EXPECT_TRUE(rigid.at("render").at("rigid_skin").get<bool>());
  EXPECT_EQ(rigid.at("render").at("agreement"), "rigid skin: every method gives the same normals");
  EXPECT_TRUE(rigid.at("render").at("error_panels").empty());
  const CliRun stats = run_skinray("stats --scene rigid");
  ASSERT_EQ(stats.exit_code, 0) << stats.all();
  EXPECT_NE(stats.out.find("rigid skin: every method gives the same normals"), std::string::npos)
      << stats.out;

  const CliRun arm = run_skinray("stats --scene arm --json");
  ASSERT_EQ(arm.exit_code, 0) << arm.all();
  const json doc = json::parse(arm.out);
  EXPECT_FALSE(doc.at("rigid_skin").get<bool>());
  EXPECT_EQ(doc.at("agreement"), "eq3 = blended here: no bone scales");
  EXPECT_EQ(doc.at("same_normals"), json::parse(R"([["eq3", "blended"]])"));
  // Both keys stay (they are stable), with the same figures.
  for (const char* key : {"mean_deg", "p95_deg", "max_deg"})
    EXPECT_NEAR(doc.at("methods").at("eq3").at("vs_exact").at(key).get<double>(),
                doc.at("methods").at("blended").at("vs_exact").at(key).get<double>(), 1e-3)
        << key;
  const CliRun text = run_skinray("stats --scene arm");
  EXPECT_NE(text.out.find("eq3 = blended "), std::string::npos) << text.out;
  // A scaled bone: no such note.
  const json scaled = json::parse(run_skinray("stats --scene scale --json").out);
  EXPECT_EQ(scaled.at("agreement"), "");
}

}  // namespace
}  // namespace skinray::test
