// Morph targets from the command line, on the built-in "bulge" (a corrective target whose weights
// channel follows the bend): info lists them, stats and its JSON name the weights at the posed
// time and the morph normal error, --morph sets a weight by name or index over the animation's,
// and a bad --morph is refused with exit code 2 before anything is written.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

using test::CliRun;
using test::run_skinray;

nlohmann::json bulge_stats(const std::string& arguments) {
  const CliRun run = run_skinray("stats --scene bulge --resolution 24 --json " + arguments);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  return run.exit_code == 0 ? nlohmann::json::parse(run.out) : nlohmann::json();
}

TEST(MorphCli, InfoListsTargetsTheirDeltasAndTheAnimationThatDrivesThem) {
  const CliRun run = run_skinray("info --scene bulge --resolution 16");
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("morphs       1 node(s) with morph targets"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("node 0 'root': 1 target(s); animated by 'bend'"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("#0   bulge                    PN   weight 0"), std::string::npos)
      << run.out;
  // Characters without targets say nothing of morphs.
  const CliRun arm = run_skinray("info --scene arm --resolution 16");
  EXPECT_EQ(arm.out.find("morph"), std::string::npos) << arm.out;
}

TEST(MorphCli, StatsNameTheWeightsAtThePosedTimeAndTheMorphNormalError) {
  const nlohmann::json at = bulge_stats("--time 0.6");
  ASSERT_TRUE(at.contains("morph")) << at.dump(1);
  const nlohmann::json& target = at["morph"]["weights"][0]["targets"][0];
  EXPECT_EQ(target["name"], "bulge");
  EXPECT_NEAR(target["weight"].get<double>(), 0.6, 1e-6);  // the channel's LINEAR 0 -> 1 over 1 s
  const nlohmann::json& error = at["morph"]["normal_error"];
  ASSERT_TRUE(error.is_object()) << at.dump(1);
  EXPECT_GT(error["count"].get<int>(), 100);
  // The bulge's normal deltas are its surface's at weight 1; at 0.6 their linear blend is off by
  // a little, and the coarse mesh's gradients add their own share.
  EXPECT_GT(error["max_deg"].get<double>(), 0.0);
  EXPECT_LT(error["max_deg"].get<double>(), 2.0);

  // By name and by index, over the animation: weight 0 is no morph at all.
  const nlohmann::json off = bulge_stats("--time 0.6 --morph bulge=0");
  EXPECT_EQ(off["morph"]["weights"][0]["targets"][0]["weight"], 0.0);
  EXPECT_TRUE(off["morph"]["normal_error"].is_null());
  const nlohmann::json by_index = bulge_stats("--time 0.6 --morph 0=0.25");
  EXPECT_NEAR(by_index["morph"]["weights"][0]["targets"][0]["weight"].get<double>(), 0.25, 1e-7);
  // The morph changes the surface the methods are measured on.
  EXPECT_NE(at["methods"]["blended"]["vs_exact"]["max_deg"],
            off["methods"]["blended"]["vs_exact"]["max_deg"]);
  // Without targets, no "morph" key.
  const CliRun arm = run_skinray("stats --scene arm --resolution 16 --json --time 0.6");
  ASSERT_EQ(arm.exit_code, 0) << arm.all();
  EXPECT_FALSE(nlohmann::json::parse(arm.out).contains("morph"));
}

TEST(MorphCli, ABadMorphIsRefusedWithExitCode2) {
  const CliRun typo = run_skinray("stats --scene bulge --resolution 16 --morph bulg=1");
  EXPECT_EQ(typo.exit_code, 2) << typo.all();
  EXPECT_NE(typo.err.find("no morph target 'bulg'; did you mean 'bulge'?"), std::string::npos)
      << typo.err;
  const CliRun none = run_skinray("stats --scene arm --resolution 16 --morph bulge=1");
  EXPECT_EQ(none.exit_code, 2) << none.all();
  EXPECT_NE(none.err.find("it has no morph targets"), std::string::npos) << none.err;
  for (const char* bad : {"bulge", "bulge=", "=1", "bulge=nan", "bulge=1e9", "bulge=x"}) {
    const CliRun run = run_skinray(std::string("stats --scene bulge --morph ") + bad);
    EXPECT_EQ(run.exit_code, 2) << bad << ": " << run.all();
    EXPECT_NE(run.err.find("expected NAME=WEIGHT"), std::string::npos) << run.err;
  }
  const CliRun index = run_skinray("stats --scene bulge --resolution 16 --morph 1=1");
  EXPECT_EQ(index.exit_code, 2) << index.all();
}

}  // namespace
}  // namespace skinray
