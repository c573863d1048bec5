// `skinray stats --by-joint / --over-time / --plot` end to end: JSON keys and values against the
// library in-process, the text lines, the chart files, and exit code 2 with no file on bad input.
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/builtin_characters.h"
#include "skinning/joint_error_stats.h"
#include "skinning/posing.h"
#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;

nlohmann::ordered_json stats_json(const std::string& arguments) {
  // At the most bent pose, where the oracles pose the built-ins.
  const test::CliRun run = test::run_skinray("stats " + arguments + " --time bent --json");
  EXPECT_EQ(run.exit_code, 0) << arguments << ": " << run.err;
  return run.exit_code == 0 ? nlohmann::ordered_json::parse(run.out) : nlohmann::ordered_json{};
}

void expect_stats(const nlohmann::ordered_json& json, const AngleErrorStats& expected) {
  EXPECT_EQ(json.at("count"), expected.count);
  EXPECT_NEAR(json.at("mean_deg").get<double>(), expected.mean_deg, 1e-9);
  EXPECT_NEAR(json.at("p95_deg").get<double>(), expected.p95_deg, 1e-9);
  EXPECT_NEAR(json.at("max_deg").get<double>(), expected.max_deg, 1e-9);
  EXPECT_NEAR(json.at("over15").get<double>(), expected.over15, 1e-12);
}

TEST(StatsByJointCli, JsonListsEveryJointWorstFirstWithTheLibrarysNumbers) {
  const nlohmann::ordered_json doc = stats_json("--scene arm --resolution 16 --by-joint");
  const nlohmann::ordered_json& joints = doc.at("joints");
  ASSERT_EQ(joints.size(), 2u);  // shoulder and elbow
  // Oracle: the library in-process at the same pose.
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const PosedCharacter posed = pose_at(prepared, 0, 1.0, kLinearBlendMethods);
  const std::vector<JointErrorStats> expected =
      joint_error_stats(prepared, posed, kLinearBlendMethods, NormalMethod::kEq2);
  std::size_t total = 0;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const nlohmann::ordered_json& joint = joints[j];
    EXPECT_EQ(joint.at("name"), expected[j].name);
    EXPECT_EQ(joint.at("index"), expected[j].node);
    EXPECT_EQ(joint.at("vertices"), expected[j].vertices);
    total += joint.at("vertices").get<std::size_t>();
    for (NormalMethod m : kLinearBlendMethods) {
      SCOPED_TRACE(expected[j].name + " " + std::string(method_name(m)));
      const nlohmann::ordered_json& s = joint.at("methods").at(std::string(method_name(m)));
      expect_stats(s.at("vs_exact"), expected[j].vs_exact[method_index(m)]);
      expect_stats(s.at("vs_recomputed"), expected[j].vs_recomputed[method_index(m)]);
    }
    if (j > 0) {
      EXPECT_GE(joints[j - 1]["methods"]["eq2"]["vs_exact"]["p95_deg"].get<double>(),
                joint["methods"]["eq2"]["vs_exact"]["p95_deg"].get<double>());
    }
  }
  EXPECT_EQ(total, doc.at("vertices").get<std::size_t>());
  EXPECT_EQ(joints[0].at("name"), "shoulder");  // see the table below
  EXPECT_FALSE(doc.contains("over_time"));
}

TEST(StatsByJointCli, TextShowsTheWorstJointsAndRankByChangesTheOrder) {
  const test::CliRun run = test::run_skinray("stats --scene arm --resolution 16 --by-joint");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("Worst joints by eq2 p95 against exact (2 of 2"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("\n  shoulder "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\n  elbow "), std::string::npos) << run.out;
  // The order follows --rank-by: the JSON order is by that method's p95.
  for (const char* method : {"eq3", "recomputed"}) {
    const nlohmann::ordered_json doc =
        stats_json(std::string("--scene arm --resolution 16 --by-joint --rank-by ") + method);
    const nlohmann::ordered_json& joints = doc.at("joints");
    ASSERT_EQ(joints.size(), 2u);
    EXPECT_GE(joints[0]["methods"][method]["vs_exact"]["p95_deg"].get<double>(),
              joints[1]["methods"][method]["vs_exact"]["p95_deg"].get<double>())
        << method;
  }
}

TEST(StatsByJointCli, UnknownRankByMethodExitsWith2) {
  const test::CliRun run = test::run_skinray("stats --by-joint --rank-by eq9");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--rank-by"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("eq9"), std::string::npos) << run.err;
  EXPECT_EQ(run.out.find("Angle to"), std::string::npos) << "no table";
}

TEST(StatsOverTimeCli, EvenlySpacedTimesAndTheWorstTime) {
  const nlohmann::ordered_json doc = stats_json("--scene arm --resolution 12 --over-time 5");
  const nlohmann::ordered_json& over_time = doc.at("over_time");
  ASSERT_EQ(over_time.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(over_time[i].at("time").get<double>(), 0.5 * i, 1e-12);  // the bend: 0 to 2 s
    for (const char* key : {"mean_deg", "p95_deg", "max_deg"})
      EXPECT_TRUE(over_time[i]["methods"]["eq2"]["vs_exact"].contains(key)) << key;
  }
  EXPECT_GT(over_time[2]["methods"]["eq2"]["vs_exact"]["p95_deg"].get<double>(),
            over_time[1]["methods"]["eq2"]["vs_exact"]["p95_deg"].get<double>());
  const test::CliRun text = test::run_skinray("stats --scene arm --resolution 12 --over-time 5");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("5 times from 0.0000 to 2.0000 s"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find(" deg at 1.0000 s"), std::string::npos) << text.out;  // most bent
  // Without N: 32 times (the default).
  EXPECT_EQ(stats_json("--scene arm --resolution 12 --over-time").at("over_time").size(), 32u);
  const test::CliRun one = test::run_skinray("stats --over-time 1");
  EXPECT_EQ(one.exit_code, 2);
  EXPECT_NE(one.err.find("--over-time"), std::string::npos) << one.err;
}

TEST(StatsByJointCli, HelpDescribesTheNewOptions) {
  const test::CliRun run = test::run_skinray("stats --help");
  ASSERT_EQ(run.exit_code, 0);
  for (const char* text : {"--by-joint", "--rank-by", "--over-time", "--plot", "FILE.svg",
                           "evenly spaced", "inclusive"})
    EXPECT_NE(run.out.find(text), std::string::npos) << text;
}

TEST(StatsPlotCli, BadExtensionExitsWith2AndWritesNothing) {
  const fs::path folder = test::fresh_folder("stats_plot_bad_extension");
  for (const char* name : {"plot.txt", "plot", "plot.svg.gz"}) {
    const test::CliRun run = test::run_skinray(
        {"stats", "--scene", "arm", "--resolution", "12", "--plot", (folder / name).string()});
    EXPECT_EQ(run.exit_code, 2) << name;
    EXPECT_NE(run.err.find(".svg or .png"), std::string::npos) << run.err;
    EXPECT_EQ(run.out.find("Angle to"), std::string::npos) << "checked before any work";
  }
  const test::CliRun missing_folder =
      test::run_skinray({"stats", "--plot", (folder / "missing" / "plot.svg").string()});
  EXPECT_EQ(missing_folder.exit_code, 2);
  EXPECT_TRUE(test::files_in(folder).empty());
}

TEST(StatsPlotCli, WritesAnSvgAndAPngOfTheCharts) {
  const fs::path folder = test::fresh_folder("stats_plot_files");
  const fs::path svg = folder / "errors.svg", png = folder / "errors.png";
  ASSERT_EQ(
      test::run_skinray({"stats", "--scene", "arm", "--resolution", "12", "--plot", svg.string()})
          .exit_code,
      0);
  const std::string document = test::read_file(svg);
  EXPECT_EQ(document.rfind("<?xml", 0), 0u);
  EXPECT_NE(document.find("<svg"), std::string::npos);
  EXPECT_NE(document.find("</svg>"), std::string::npos);
  // With --over-time, a third chart beside the two distributions.
  ASSERT_EQ(test::run_skinray({"stats", "--scene", "arm", "--resolution", "12", "--over-time", "4",
                               "--plot", png.string()})
                .exit_code,
            0);
  auto in = OIIO::ImageInput::open(png.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_EQ(in->spec().width, 3 * 560);
  EXPECT_EQ(in->spec().height, 400);
  std::vector<unsigned char> pixels(static_cast<std::size_t>(3 * 560) * 400 * 3);
  EXPECT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, pixels.data()));
  EXPECT_EQ(test::files_in(folder), (std::vector<std::string>{"errors.png", "errors.svg"}));
}

}  // namespace
}  // namespace skinray
