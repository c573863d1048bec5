// Tangents as a user sees them: `info` says where each primitive's came from, and
// `pose --rest --tangents` writes the bind pose with them for any other tool to check.
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"
#include "tests/scenes/gltf_model.h"
#include "tests/scenes/gltf_sheet_model.h"

namespace skinray {
namespace {

struct Ply {
  std::string header;
  std::size_t vertices = 0, faces = 0;
  std::vector<std::vector<float>> vertex;  // the floats of each vertex
  std::vector<glm::uvec3> triangles;
};

// A binary PLY with float vertex properties and a uchar/uint face list, as skinray writes it.
Ply read_ply(const std::filesystem::path& path) {
  const std::string bytes = test::read_file(path);
  Ply ply;
  const std::size_t end = bytes.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  ply.header = bytes.substr(0, end);
  std::size_t properties = 0, at = 0;
  bool in_vertex = false;
  std::istringstream lines(ply.header);
  for (std::string text; std::getline(lines, text);) {
    std::istringstream words(text);
    std::string word, kind;
    words >> word >> kind;
    if (word == "element") {
      in_vertex = kind == "vertex";
      (in_vertex ? ply.vertices : ply.faces) = std::stoul(text.substr(text.rfind(' ') + 1));
    }
    if (in_vertex && word == "property" && kind == "float") ++properties;
  }
  at = end + 11;
  EXPECT_EQ(bytes.size(), at + ply.vertices * properties * 4 + ply.faces * 13);
  if (bytes.size() != at + ply.vertices * properties * 4 + ply.faces * 13) return ply;
  for (std::size_t v = 0; v < ply.vertices; ++v) {
    std::vector<float> values(properties);
    std::memcpy(values.data(), bytes.data() + at, 4 * properties);
    at += 4 * properties;
    ply.vertex.push_back(values);
  }
  for (std::size_t f = 0; f < ply.faces; ++f) {
    uint32_t index[3];
    std::memcpy(index, bytes.data() + at + 1, 12);
    at += 13;
    ply.triangles.emplace_back(index[0], index[1], index[2]);
  }
  return ply;
}

std::string quoted(const std::filesystem::path& path) {
  std::string text = "'";
  text += path.string();
  text += "'";
  return text;
}

TEST(TangentsCli, PoseRestTangentsWritesTheReferenceMikkTSpaceFrames) {
  const std::filesystem::path dir = test::fresh_test_folder();
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  test::sheet_model(sheet, {}).write_gltf(dir / "sheet.gltf");
  const test::CliRun pose =
      test::run_skinray("pose --rest --tangents " + quoted(dir / "sheet.gltf") + " --out " +
                        quoted(dir / "rest.ply"));
  ASSERT_EQ(pose.exit_code, 0) << pose.all();
  EXPECT_NE(pose.out.find("bind pose, tangents in 1 of them"), std::string::npos) << pose.out;
  const Ply ply = read_ply(dir / "rest.ply");
  EXPECT_NE(ply.header.find("property float tx\nproperty float ty\nproperty float tz\n"
                            "property float tw\n"),
            std::string::npos)
      << ply.header;
  EXPECT_NE(ply.header.find("comment tx ty tz tw: the tangent and its handedness"),
            std::string::npos);
  ASSERT_EQ(ply.triangles.size(), sheet.positions.size() / 3);
  ASSERT_EQ(ply.vertices, test::rest_mesh(sheet, true).positions.size() + 5);  // mirror line
  // Each corner, through the written faces: the file's position, normal and the reference's
  // tangent.
  std::vector<glm::vec4> corners;
  for (std::size_t t = 0; t < ply.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::vector<float>& v = ply.vertex[ply.triangles[t][k]];
      ASSERT_EQ(v.size(), 10u);
      const std::size_t c = 3 * t + k;
      EXPECT_EQ(glm::vec3(v[0], v[1], v[2]), sheet.positions[c]) << c;
      EXPECT_NEAR(glm::dot(glm::vec3(v[3], v[4], v[5]), glm::normalize(sheet.normals[c])), 1.0f,
                  1e-6f)
          << c;
      corners.emplace_back(v[6], v[7], v[8], v[9]);
    }
  test::expect_reference_tangents(sheet, corners, "pose --rest");
}

// Posed tangents: the sheet is rigid and unmoved, so the posed frame of exact and eq2 is the
// rest frame, the reference's tangents; recomputed's come from MikkTSpace on the posed mesh
// with its recomputed normals: unit, orthogonal to those normals, of the same handedness.
TEST(TangentsCli, PoseTangentsWritesEachMethodsPosedFrame) {
  const std::filesystem::path dir = test::fresh_test_folder();
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  test::sheet_model(sheet, {}).write_gltf(dir / "sheet.gltf");
  for (const char* method : {"exact", "eq2", "recomputed"}) {
    SCOPED_TRACE(method);
    const test::CliRun pose =
        test::run_skinray("pose --tangents --method " + std::string(method) + " " +
                          quoted(dir / "sheet.gltf") + " --out " + quoted(dir / "posed.ply"));
    ASSERT_EQ(pose.exit_code, 0) << pose.all();
    const Ply ply = read_ply(dir / "posed.ply");
    EXPECT_NE(ply.header.find(std::string("tangents: ") + method), std::string::npos);
    ASSERT_EQ(ply.triangles.size(), sheet.positions.size() / 3);
    std::vector<glm::vec4> corners;
    for (std::size_t t = 0; t < ply.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::vector<float>& v = ply.vertex[ply.triangles[t][k]];
        ASSERT_EQ(v.size(), 10u);
        const glm::vec3 n(v[3], v[4], v[5]), tangent(v[6], v[7], v[8]);
        EXPECT_NEAR(glm::length(tangent), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(tangent, n), 0.0f, 1e-5f);
        corners.emplace_back(tangent, v[9]);
      }
    if (std::string(method) != "recomputed") {
      test::expect_reference_tangents(sheet, corners, method);
    } else {
      for (std::size_t c = 0; c < corners.size(); ++c)
        EXPECT_EQ(corners[c].w, sheet.tangents[c].w) << c;
    }
  }
}

TEST(TangentsCli, PoseRestTangentsOfPrimitivesWithoutUvsAreZero) {
  const std::filesystem::path dir = test::fresh_test_folder();
  test::make_two_bone_model().write_gltf(dir / "m.gltf");
  const test::CliRun pose = test::run_skinray("pose --rest --tangents " + quoted(dir / "m.gltf") +
                                              " --out " + quoted(dir / "rest.ply"));
  ASSERT_EQ(pose.exit_code, 0) << pose.all();
  const Ply ply = read_ply(dir / "rest.ply");
  ASSERT_EQ(ply.vertices, 9u);
  for (const std::vector<float>& v : ply.vertex) {
    ASSERT_EQ(v.size(), 10u);
    EXPECT_EQ(glm::vec4(v[6], v[7], v[8], v[9]), glm::vec4(0.0f));
  }
  // The bind pose is the file's data: the quad's first vertex as stored, (1, 0, 0).
  EXPECT_EQ(glm::vec3(ply.vertex[0][0], ply.vertex[0][1], ply.vertex[0][2]),
            glm::vec3(1.0f, 0.0f, 0.0f));
}

TEST(TangentsCli, BadCombinationsExitTwoBeforeWriting) {
  const std::filesystem::path dir = test::fresh_test_folder();
  test::sheet_model(test::reference_mesh("mirrored_sheet"), {}).write_gltf(dir / "sheet.gltf");
  const std::string model = quoted(dir / "sheet.gltf");
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"--tangents --method exact --out " + quoted(dir / "a.obj"), "OBJ has no tangent attribute"},
      {"--rest --tangents --out " + quoted(dir / "a.obj"), "OBJ has no tangent attribute"},
      {"--rest --method exact --out " + quoted(dir / "a.ply"), "--method does not apply"},
      {"--out " + quoted(dir / "a.ply"), "--method is required (or --rest for the bind pose)"},
  };
  for (const auto& c : cases) {
    const test::CliRun run = test::run_skinray("pose " + model + " " + c.arguments);
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.all();
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.arguments << "\n" << run.err;
  }
  EXPECT_EQ(test::files_in(dir), (std::vector<std::string>{"sheet.gltf"}));
}

TEST(TangentsCli, InfoSaysWhereEachPrimitivesTangentsCameFrom) {
  const std::filesystem::path dir = test::fresh_test_folder();
  const test::ReferenceMesh sheet = test::reference_mesh("mirrored_sheet");
  test::sheet_model(sheet, {}).write_gltf(dir / "generated.gltf");
  test::SheetSpec with_file_tangents;
  with_file_tangents.tangents.assign(4 * test::rest_mesh(sheet, true).positions.size(), 1.0f);
  test::sheet_model(sheet, with_file_tangents).write_gltf(dir / "file.gltf");
  test::SheetSpec plain;
  plain.normal_map = false;
  test::sheet_model(sheet, plain).write_gltf(dir / "plain.gltf");
  for (const auto& [file, source] : {std::pair<std::string, std::string>{"generated", "generated"},
                                     {"file", "file"},
                                     {"plain", "none"}}) {
    const test::CliRun info = test::run_skinray("info " + quoted(dir / (file + ".gltf")));
    ASSERT_EQ(info.exit_code, 0) << info.all();
    EXPECT_NE(info.out.find(" tangents  normals\n"), std::string::npos) << info.out;
    const std::size_t row = info.out.find("\n  sheet ");
    ASSERT_NE(row, std::string::npos) << info.out;
    const std::string line = info.out.substr(row + 1, info.out.find('\n', row + 1) - row - 1);
    EXPECT_NE(line.find(" " + source + " "), std::string::npos) << file << ": " << line;
    EXPECT_NE(info.out.find(file == "plain" ? "materials    1 (0 with a normal map)"
                                            : "materials    1 (1 with a normal map)"),
              std::string::npos)
        << info.out;
  }
}

// stats: the angle of each method's posed tangent to exact's. The sheet is rigid and unmoved,
// so every method's frame is exact's (0 degrees); on CesiumMan (shared, when present) the
// engine methods' A t misses the weight-gradient term and exact's is 0 against itself.
TEST(TangentsCli, StatsMeasuresEachMethodsTangentAgainstExact) {
  const std::filesystem::path dir = test::fresh_test_folder();
  test::sheet_model(test::reference_mesh("mirrored_sheet"), {}).write_gltf(dir / "sheet.gltf");
  const test::CliRun sheet = test::run_skinray("stats --json " + quoted(dir / "sheet.gltf"));
  ASSERT_EQ(sheet.exit_code, 0) << sheet.all();
  const nlohmann::json doc = nlohmann::json::parse(sheet.out);
  ASSERT_TRUE(doc.contains("tangents")) << sheet.out;
  EXPECT_EQ(doc["tangents"]["parts"], 1);
  EXPECT_EQ(doc["tangents"]["vertices"],
            test::rest_mesh(test::reference_mesh("mirrored_sheet"), true).positions.size() + 5);
  for (const char* m : {"exact", "eq2", "eq3", "blended"})
    EXPECT_LT(doc["tangents"][m]["vs_exact"]["max_deg"].get<double>(), 1e-3) << m;
  const test::CliRun text = test::run_skinray("stats " + quoted(dir / "sheet.gltf"));
  EXPECT_NE(text.out.find("Tangent angle to exact's (J t), degrees"), std::string::npos)
      << text.out;

  const std::filesystem::path cesium =
      std::filesystem::path(SKINRAY_SHARED_MODELS) / "CesiumMan.glb";
  if (!std::filesystem::exists(cesium))
    GTEST_SKIP() << "shared model " << cesium << " is absent; the real-character half skipped";
  const test::CliRun plain = test::run_skinray("stats " + quoted(cesium));
  EXPECT_NE(plain.out.find("--tangents generates frames"), std::string::npos) << plain.out;
  const test::CliRun run = test::run_skinray("stats --tangents --json " + quoted(cesium));
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const nlohmann::json c = nlohmann::json::parse(run.out);
  EXPECT_EQ(c["tangents"]["vertices"], 3273 + 299);
  EXPECT_EQ(c["tangents"]["exact"]["vs_exact"]["max_deg"].get<double>(), 0.0);
  for (const char* m : {"eq2", "eq3", "blended"}) {
    EXPECT_GT(c["tangents"][m]["vs_exact"]["p95_deg"].get<double>(), 0.5) << m;
    EXPECT_LT(c["tangents"][m]["vs_exact"]["mean_deg"].get<double>(), 45.0) << m;
  }
  EXPECT_TRUE(c["tangents"].contains("recomputed"));
}

}  // namespace
}  // namespace skinray
