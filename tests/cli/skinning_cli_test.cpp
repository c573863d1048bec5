// --skinning lbs|dqs end to end (issue 15): stats, pose, render, compare (one row per model),
// the refusals of the other model's methods, and a bad value; each checked against the library
// in-process where it gives numbers.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"
#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::run_skinray;

constexpr SkinningModel kDqs = SkinningModel::kDualQuaternion;

nlohmann::ordered_json parse_json(const std::string& text) {
  return nlohmann::ordered_json::parse(text);
}

TEST(SkinningCli, StatsUnderDqsNamesItAndHasTheLibrarysNumbers) {
  const CliRun run =
      run_skinray("stats --scene arm --resolution 16 --skinning dqs --time bent --json");
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::ordered_json doc = parse_json(run.out);
  EXPECT_EQ(doc.at("skinning"), "dqs");
  std::vector<std::string> order;
  for (const auto& [name, value] : doc.at("methods").items()) order.push_back(name);
  EXPECT_EQ(order, (std::vector<std::string>{"exact", "rotation", "recomputed"}));
  std::vector<std::string> fallbacks;
  for (const auto& [name, value] : doc.at("fallbacks").items()) fallbacks.push_back(name);
  EXPECT_EQ(fallbacks, order);

  // Oracle: the same pipeline in-process, posed by DQS.
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const double time = doc.at("time").get<double>();
  const PosedCharacter posed = pose_at(prepared, 0, time, kDualQuaternionMethods, {}, kDqs);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, kDualQuaternionMethods);
  for (NormalMethod method : kDualQuaternionMethods) {
    const std::string name(method_name(method));
    SCOPED_TRACE(name);
    const int i = method_index(method);
    EXPECT_EQ(doc.at("methods").at(name).at("fallback_vertices"), posed.fallback_vertices[i]);
    for (const auto& [reference, expected] : {std::pair{"vs_exact", stats.vs_exact[i]},
                                              std::pair{"vs_recomputed", stats.vs_recomputed[i]}}) {
      const nlohmann::ordered_json& s = doc.at("methods").at(name).at(reference);
      EXPECT_NEAR(s.at("mean_deg").get<double>(), expected.mean_deg, 1e-9);
      EXPECT_NEAR(s.at("p95_deg").get<double>(), expected.p95_deg, 1e-9);
      EXPECT_NEAR(s.at("max_deg").get<double>(), expected.max_deg, 1e-9);
      EXPECT_NEAR(s.at("over15").get<double>(), expected.over15, 1e-12);
    }
  }
  // Not LBS's numbers under another name: exact against recomputed differs between the models.
  const PosedCharacter lbs = pose_at(prepared, 0, time, kLinearBlendMethods);
  const CharacterErrorStats lbs_stats = character_error_stats(prepared, lbs, kLinearBlendMethods);
  const double dqs_mean = doc["methods"]["exact"]["vs_recomputed"]["mean_deg"].get<double>();
  EXPECT_NE(dqs_mean, lbs_stats.vs_recomputed[method_index(NormalMethod::kExact)].mean_deg);
  EXPECT_GT(doc["methods"]["rotation"]["vs_exact"]["max_deg"].get<double>(), 0.1);

  // The default is lbs, and says so.
  const CliRun lbs_run = run_skinray("stats --scene arm --resolution 16 --time bent --json");
  ASSERT_EQ(lbs_run.exit_code, 0) << lbs_run.all();
  EXPECT_EQ(parse_json(lbs_run.out).at("skinning"), "lbs");
  EXPECT_TRUE(parse_json(lbs_run.out).at("methods").contains("eq2"));
}

TEST(SkinningCli, StatsTableAndJointsUnderDqs) {
  // The bending arm: under the twist DQS's rotation equals exact, one row "exact = rotation".
  const CliRun run =
      run_skinray("stats --scene arm --resolution 16 --skinning dqs --time bent --by-joint");
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("skinning    dqs (dual quaternion skinning)"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("Worst joints by rotation"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\n  rotation "), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("\n  eq2 "), std::string::npos) << run.out;
}

TEST(SkinningCli, OtherModelsMethodsAreRefusedWithNoOutput) {
  const fs::path dir = test::fresh_test_folder();
  struct Case {
    std::string arguments;
    fs::path output;
    std::string says;
  };
  const Case cases[] = {
      {"render --resolution 16 --size 32x24 --spp 1 --skinning dqs --method eq2 -o ",
       dir / "eq2.png", "--method eq2: a linear blend skinning method"},
      {"render --resolution 16 --size 32x24 --spp 1 --skinning dqs --method blended -o ",
       dir / "blended.png", "exact, rotation, recomputed"},
      {"render --resolution 16 --size 32x24 --spp 1 --method rotation -o ", dir / "rot.png",
       "--method rotation: a dual quaternion skinning method (--skinning dqs)"},
      {"compare --resolution 16 --size 32x24 --spp 1 --skinning dqs --methods eq3 -o ",
       dir / "cmp.png", "--methods eq3: a linear blend skinning method"},
      {"compare --resolution 16 --size 32x24 --spp 1 --methods rotation -o ", dir / "cmp2.png",
       "--methods rotation"},
      {"pose --resolution 16 --skinning dqs --method eq2 --out ", dir / "p.ply", "eq2"},
      {"turntable --resolution 16 --size 32x24 --spp 1 --frames 2 --skinning dqs --method eq3 -o ",
       dir / "frames", "--method eq3"},
      {"stats --resolution 16 --skinning dqs --by-joint --rank-by eq2 --plot ", dir / "p.svg",
       "--rank-by eq2"},
  };
  for (const Case& c : cases) {
    const CliRun run = run_skinray(c.arguments + c.output.string());
    EXPECT_EQ(run.exit_code, 2) << c.arguments << run.all();
    EXPECT_NE(run.err.find(c.says), std::string::npos) << c.arguments << run.err;
    EXPECT_FALSE(fs::exists(c.output)) << c.output;
  }
  EXPECT_TRUE(test::files_in(dir).empty());
}

TEST(SkinningCli, BadSkinningValueExits2ListingTheChoices) {
  const fs::path dir = test::fresh_test_folder();
  for (const std::string& command : std::vector<std::string>{
           "stats --resolution 16 --skinning qds",
           "render --resolution 16 --skinning qds -o " + (dir / "a.png").string(),
           "report --resolution 16 --skinning lbs,dqs -o " + (dir / "report").string(),
           "compare --resolution 16 --skinning lbs,lbs -o " + (dir / "c.png").string()}) {
    const CliRun run = run_skinray(command);
    EXPECT_EQ(run.exit_code, 2) << command << run.all();
    EXPECT_NE(run.err.find("--skinning"), std::string::npos) << command << run.err;
    EXPECT_NE(run.err.find("lbs, dqs"), std::string::npos) << command << run.err;
  }
  EXPECT_TRUE(test::files_in(dir).empty());
}

// The vertex positions of a binary PLY written by `skinray pose` (x y z nx ny nz floats).
std::vector<float> ply_positions(const fs::path& file) {
  const std::string bytes = test::read_file(file);
  const std::size_t end = bytes.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  std::istringstream header(bytes.substr(0, end));
  std::size_t vertices = 0;
  for (std::string line; std::getline(header, line);)
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
  std::vector<float> positions;
  const char* data = bytes.data() + end + std::strlen("end_header\n");
  for (std::size_t v = 0; v < vertices; ++v)
    for (int c = 0; c < 3; ++c) {
      float x;
      std::memcpy(&x, data + (6 * v + c) * sizeof(float), sizeof(float));
      positions.push_back(x);
    }
  return positions;
}

TEST(SkinningCli, PosePlyUnderDqsHasTheLibrarysDqsPositions) {
  const fs::path dir = test::fresh_test_folder();
  const fs::path out = dir / "twist.ply";
  const CliRun run = run_skinray(
      "pose --scene twist --resolution 16 --skinning dqs --time bent "
      "--method rotation --out " +
      out.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_NE(run.out.find("dqs skinning"), std::string::npos) << run.out;
  const std::string bytes = test::read_file(out);
  EXPECT_NE(bytes.substr(0, bytes.find("end_header")).find("skinning: dqs"), std::string::npos);

  const Character twist = make_builtin_character("twist", 16);
  const PreparedCharacter prepared = prepare_character(twist);
  const double time = twist.showcase_time.value();  // the most twisted pose, pose's default
  const NormalMethod rotation[] = {NormalMethod::kRotation};
  const PosedCharacter dqs = pose_at(prepared, 0, time, rotation, {}, kDqs);
  const PosedCharacter lbs = pose_at(prepared, 0, time, {});
  const std::vector<float> positions = ply_positions(out);
  std::size_t at = 0;
  double max_dqs = 0.0, max_lbs = 0.0;
  for (std::size_t p = 0; p < dqs.parts.size(); ++p)
    for (std::size_t v = 0; v < dqs.parts[p].positions.size(); ++v, at += 3) {
      ASSERT_LT(at + 2, positions.size());
      const glm::vec3 file(positions[at], positions[at + 1], positions[at + 2]);
      max_dqs = std::max(max_dqs, glm::length(glm::dvec3(file) - dqs.world_position(p, v)));
      max_lbs = std::max(max_lbs, glm::length(glm::dvec3(file) - lbs.world_position(p, v)));
    }
  EXPECT_EQ(at, positions.size());
  EXPECT_LT(max_dqs, 1e-6);
  EXPECT_GT(max_lbs, 1e-2);  // the twist's candy wrapper: LBS poses it elsewhere
}

int image_height(const fs::path& file, int* width) {
  auto in = OIIO::ImageInput::open(file.string());
  EXPECT_TRUE(in) << file;
  if (!in) return 0;
  *width = in->spec().width;
  return in->spec().height;
}

TEST(SkinningCli, CompareLbsDqsHasOneRowPerSkinning) {
  const fs::path dir = test::fresh_test_folder();
  // The bending arm: under the twist eq2 = eq3 and DQS's rotation = exact, which would share
  // panels. Panels wide enough for the titles (a narrow still widens for its title).
  const std::string common =
      "compare --scene arm --resolution 16 --size 160x60 --spp 1 --time bent -o ";
  const CliRun two = run_skinray(common + (dir / "both.png").string() + " --skinning lbs,dqs");
  ASSERT_EQ(two.exit_code, 0) << two.all();
  const CliRun one = run_skinray(common + (dir / "lbs.png").string() + " --focus none");
  ASSERT_EQ(one.exit_code, 0) << one.all();
  const CliRun dqs =
      run_skinray(common + (dir / "dqs.png").string() + " --focus none --skinning dqs");
  ASSERT_EQ(dqs.exit_code, 0) << dqs.all();

  int width2 = 0, width1 = 0, width_dqs = 0;
  const int height2 = image_height(dir / "both.png", &width2);
  const int height1 = image_height(dir / "lbs.png", &width1);
  const int height_dqs = image_height(dir / "dqs.png", &width_dqs);
  // Three panels a row (exact, the engine method, its error) against LBS's five, two rows.
  EXPECT_GE(width2, 3 * 160);
  EXPECT_LT(width2, 4 * 160);
  EXPECT_GE(width1, 5 * 160);
  EXPECT_GT(height2, height1 + 60);
  // DQS alone: exact, rotation, its error: three panels in one row.
  EXPECT_EQ(width_dqs, width2);
  EXPECT_LT(height_dqs, height2);

  const nlohmann::ordered_json doc = parse_json(test::read_file(dir / "both.json"));
  EXPECT_EQ(doc.at("skinning"), (nlohmann::ordered_json{"lbs", "dqs"}));
  EXPECT_EQ(doc.at("render").at("rows"), 2);
  EXPECT_EQ(doc.at("render").at("panels_per_row"), 3);
  const nlohmann::ordered_json& rows = doc.at("skinnings");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("skinning"), "lbs");
  EXPECT_EQ(rows[0].at("engine_method"), "blended");
  EXPECT_EQ(rows[0].at("error_panel").at("method"), "blended");
  EXPECT_TRUE(rows[0].at("methods").contains("eq2"));
  EXPECT_EQ(rows[1].at("skinning"), "dqs");
  EXPECT_EQ(rows[1].at("engine_method"), "rotation");
  EXPECT_EQ(rows[1].at("error_panel").at("method"), "rotation");
  EXPECT_EQ(rows[1].at("methods").size(), 3u);
  EXPECT_FALSE(rows[1].at("methods").contains("eq2"));
  // Each row's statistics are its own model's: the library's, in-process.
  const Character arm = make_builtin_character("arm", 16);
  const PreparedCharacter prepared = prepare_character(arm);
  const double time = doc.at("time").get<double>();
  for (int r = 0; r < 2; ++r) {
    const SkinningModel model = r == 0 ? SkinningModel::kLinearBlend : kDqs;
    const PosedCharacter posed = pose_at(prepared, 0, time, skinning_methods(model), {}, model);
    const CharacterErrorStats stats =
        character_error_stats(prepared, posed, skinning_methods(model));
    const NormalMethod engine = engine_method(model);
    EXPECT_NEAR(
        rows[r]["methods"][std::string(method_name(engine))]["vs_exact"]["mean_deg"].get<double>(),
        stats.vs_exact[method_index(engine)].mean_deg, 1e-9)
        << r;
  }

  // The single-model outputs name their model.
  EXPECT_EQ(parse_json(test::read_file(dir / "dqs.json")).at("skinning"), "dqs");
  EXPECT_EQ(parse_json(test::read_file(dir / "lbs.json")).at("skinning"), "lbs");
}

TEST(SkinningCli, OnlyCompareTakesSeveralModels) {
  const fs::path dir = test::fresh_test_folder();
  const CliRun run =
      run_skinray("render --resolution 16 --skinning lbs,dqs -o " + (dir / "a.png").string());
  EXPECT_EQ(run.exit_code, 2) << run.all();
  EXPECT_NE(run.err.find("only compare takes a list"), std::string::npos) << run.err;
  const CliRun methods = run_skinray(
      "compare --resolution 16 --skinning lbs,dqs --methods "
      "recomputed -o " +
      (dir / "b.png").string());
  EXPECT_EQ(methods.exit_code, 2) << methods.all();
  EXPECT_NE(methods.err.find("--methods: with several --skinning models"), std::string::npos)
      << methods.err;
  // No close-up row in that layout: a focus joint is refused, not silently dropped.
  const CliRun focus = run_skinray("compare --resolution 16 --skinning lbs,dqs --focus elbow -o " +
                                   (dir / "c.png").string());
  EXPECT_EQ(focus.exit_code, 2) << focus.all();
  EXPECT_NE(focus.err.find("--focus elbow: with several --skinning models there is no close-up"),
            std::string::npos)
      << focus.err;
  EXPECT_TRUE(test::files_in(dir).empty());
}

TEST(SkinningCli, InfoAndHelpNameTheModels) {
  const CliRun info = run_skinray("info --scene arm");
  ASSERT_EQ(info.exit_code, 0) << info.all();
  EXPECT_NE(info.out.find("skinning     lbs (linear blend skinning, what glTF specifies"),
            std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("--skinning dqs"), std::string::npos) << info.out;
  for (const char* command :
       {"stats", "pose", "render", "compare", "turntable", "report", "check"}) {
    const CliRun help = run_skinray(std::string(command) + " --help");
    ASSERT_EQ(help.exit_code, 0) << command;
    EXPECT_NE(help.out.find("--skinning"), std::string::npos) << command;
  }
  const CliRun render = run_skinray("render --help");
  EXPECT_NE(render.out.find("rotation"), std::string::npos);
}

TEST(SkinningCli, RenderAndTurntableUnderDqs) {
  const fs::path dir = test::fresh_test_folder();
  const CliRun error = run_skinray(
      "render --scene twist --resolution 16 --size 64x48 --spp 1 "
      "--skinning dqs --method rotation --view error -o " +
      (dir / "e.png").string());
  ASSERT_EQ(error.exit_code, 0) << error.all();
  EXPECT_NE(error.out.find("rotation vs exact"), std::string::npos) << error.out;
  EXPECT_NE(error.out.find(", dqs)"), std::string::npos) << error.out;
  const CliRun turntable = run_skinray(
      "turntable --scene arm --resolution 16 --size 48x36 --spp 1 --frames 2 "
      "--skinning dqs --compare -o " +
      (dir / "frames").string());
  ASSERT_EQ(turntable.exit_code, 0) << turntable.all();
  EXPECT_NE(turntable.out.find("skinning dqs"), std::string::npos) << turntable.out;
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_0000.png"));
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_0001.png"));
}

TEST(SkinningCli, ReportUnderDqsUsesTheModelsMethods) {
  const fs::path dir = test::fresh_test_folder();
  const CliRun run = run_skinray(
      "report --scene arm --resolution 16 --spp 1 --size 64x48 "
      "--turntable-frames 0 --skinning dqs -o " +
      (dir / "report").string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::ordered_json stats = parse_json(test::read_file(dir / "report" / "stats.json"));
  EXPECT_EQ(stats.at("skinning"), "dqs");
  EXPECT_EQ(stats.at("methods").size(), 3u);
  EXPECT_TRUE(stats.at("joints").at(0).at("methods").contains("rotation"));
  EXPECT_FALSE(stats.at("over_time").at(0).at("methods").contains("eq2"));
  const nlohmann::ordered_json still = parse_json(test::read_file(dir / "report" / "compare.json"));
  EXPECT_EQ(still.at("skinning"), "dqs");
  EXPECT_EQ(still.at("render").at("error_panels").at(0).at("method"), "rotation");
  const std::string html = test::read_file(dir / "report" / "index.html");
  EXPECT_NE(html.find("skinray report: arm (dual quaternion skinning)"), std::string::npos);
  EXPECT_NE(html.find("rotation p95"), std::string::npos);
  EXPECT_EQ(html.find("eq2 p95"), std::string::npos);
}

TEST(SkinningCli, CheckSpecTakesASkinningPerCase) {
  const fs::path dir = test::fresh_test_folder();
  {
    std::ofstream spec(dir / "spec.json");
    spec << R"({"defaults": {"size": "40x30", "spp": 1, "scene": "arm"},
                "cases": [{"name": "lbs", "method": "eq2"},
                          {"name": "dqs", "skinning": "dqs", "method": "rotation"},
                          {"name": "both", "skinning": ["lbs", "dqs"], "view": "compare"}]})";
  }
  const CliRun update = run_skinray("check " + (dir / "spec.json").string() + " --update --out " +
                                    (dir / "out").string());
  ASSERT_EQ(update.exit_code, 0) << update.all();
  EXPECT_NE(update.out.find("UPDATED dqs [dqs]:"), std::string::npos) << update.out;
  EXPECT_NE(update.out.find("UPDATED both [lbs,dqs]:"), std::string::npos) << update.out;
  EXPECT_NE(update.out.find("UPDATED lbs:"), std::string::npos) << update.out;
  // The DQS still is not the LBS one.
  EXPECT_NE(test::read_file(dir / "lbs.png"), test::read_file(dir / "dqs.png"));
  const CliRun again =
      run_skinray("check " + (dir / "spec.json").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(again.exit_code, 0) << again.all();
  EXPECT_NE(again.out.find("PASS both [lbs,dqs]"), std::string::npos) << again.out;

  // Another model's method is refused before anything renders.
  {
    std::ofstream spec(dir / "bad.json");
    spec << R"({"cases": [{"name": "x", "scene": "arm", "skinning": "dqs", "method": "eq3"}]})";
  }
  const CliRun bad =
      run_skinray("check " + (dir / "bad.json").string() + " --out " + (dir / "bad_out").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.all();
  EXPECT_NE(bad.err.find("case 'x': method eq3: a linear blend skinning method"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
  // --skinning dqs is the default of the cases without a key: the lbs case's eq2 is refused.
  const CliRun dqs_default = run_skinray("check " + (dir / "spec.json").string() +
                                         " --skinning dqs --out " + (dir / "out").string());
  EXPECT_EQ(dqs_default.exit_code, 2) << dqs_default.all();
  EXPECT_NE(dqs_default.err.find("case 'lbs': method eq2"), std::string::npos) << dqs_default.err;
}

}  // namespace
}  // namespace skinray
