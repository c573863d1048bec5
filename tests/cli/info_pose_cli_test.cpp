// `skinray info` and `skinray pose` as a user runs them: exit codes, messages, output files.
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "tests/cli/cli_runner.h"
#include "tests/scenes/bad_inputs.h"

namespace skinray {
namespace {

const std::filesystem::path kModels = SKINRAY_SHARED_MODELS;

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

CommandResult run(const std::string& arguments) {
  const test::CliRun run = test::run_skinray(arguments);
  return {run.exit_code, run.all()};
}

std::string quoted(const std::filesystem::path& path) {
  return "'" + path.string() + "'";
}

std::size_t files_in(const std::filesystem::path& dir) {
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) count += !entry.is_directory();
  return count;
}

class CliBadInput : public ::testing::TestWithParam<test::BadInput> {};

TEST_P(CliBadInput, ExitsTwoWithMessageAndWritesNothing) {
  const test::BadInput& bad = GetParam();
  test::TempDir dir;
  const std::filesystem::path input = dir / bad.file;
  bad.write(input);
  const std::size_t files_before = files_in(dir.path());
  for (const char* extension : {".ply", ".obj"}) {
    const std::filesystem::path out = dir / (std::string("posed") + extension);
    const CommandResult pose =
        run("pose " + quoted(input) + " --method exact --out " + quoted(out));
    EXPECT_EQ(pose.exit_code, 2) << pose.out;
    EXPECT_NE(pose.out.find(input.string()), std::string::npos) << pose.out;
    EXPECT_NE(pose.out.find(bad.problem), std::string::npos) << pose.out;
    EXPECT_EQ(pose.out.find("internal error"), std::string::npos) << pose.out;
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_EQ(files_in(dir.path()), files_before);  // no temporary left behind either
  }
  const CommandResult info = run("info " + quoted(input));
  EXPECT_EQ(info.exit_code, 2) << info.out;
  EXPECT_NE(info.out.find(bad.problem), std::string::npos) << info.out;
}

INSTANTIATE_TEST_SUITE_P(Files, CliBadInput, ::testing::ValuesIn(test::bad_inputs()),
                         [](const auto& info) { return info.param.name; });

TEST(Cli, UnknownMethodOrExtensionExitsTwoBeforeWriting) {
  test::TempDir dir;
  test::make_two_bone_model().write_gltf(dir / "m.gltf");
  const CommandResult method =
      run("pose " + quoted(dir / "m.gltf") + " --method phong --out " + quoted(dir / "o.ply"));
  EXPECT_EQ(method.exit_code, 2);
  EXPECT_NE(method.out.find("unknown method"), std::string::npos) << method.out;
  const CommandResult extension =
      run("pose " + quoted(dir / "m.gltf") + " --method exact --out " + quoted(dir / "o.stl"));
  EXPECT_EQ(extension.exit_code, 2);
  EXPECT_NE(extension.out.find("--out writes a mesh, so its name ends in .ply or .obj (not .stl)"),
            std::string::npos)
      << extension.out;
  const CommandResult missing_out = run("pose " + quoted(dir / "m.gltf") + " --method exact");
  EXPECT_EQ(missing_out.exit_code, 2);
  EXPECT_EQ(files_in(dir.path()), 1u);
}

template <typename T>
T read_le(const std::string& bytes, std::size_t& at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

// The generated two-bone model posed at rest, read back from the PLY: the hand-computed
// positions of both parts, in traversal and accessor order, and the offset face list. The quad
// has no NORMAL, so it is flat shaded (glTF 2.0): its second triangle gets copies of the two
// vertices it shares (4 = 2, 5 = 1) after the quad's own four.
TEST(Cli, PosePlyHoldsTheHandComputedSceneInTraversalOrder) {
  test::TempDir dir;
  test::make_two_bone_model().write_gltf(dir / "m.gltf");
  const CommandResult pose =
      run("pose " + quoted(dir / "m.gltf") + " --method exact --out " + quoted(dir / "posed.ply"));
  ASSERT_EQ(pose.exit_code, 0) << pose.out;
  std::ifstream in(dir / "posed.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const std::size_t body = bytes.find("end_header\n") + 11;
  ASSERT_NE(bytes.find("element vertex 9\n"), std::string::npos);
  ASSERT_NE(bytes.find("element face 3\n"), std::string::npos);
  ASSERT_EQ(bytes.size(), body + 9 * 24 + 3 * 13);
  std::vector<float> expected = test::kQuadPosedByHand;
  for (int copy : {2, 1})
    expected.insert(expected.end(), test::kQuadPosedByHand.begin() + 3 * copy,
                    test::kQuadPosedByHand.begin() + 3 * copy + 3);
  expected.insert(expected.end(), test::kTrianglePosedByHand.begin(),
                  test::kTrianglePosedByHand.end());
  std::size_t at = body;
  for (int v = 0; v < 9; ++v) {
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(read_le<float>(bytes, at), expected[3 * v + c], 1e-5) << "vertex " << v;
    float length2 = 0;
    for (int c = 0; c < 3; ++c) length2 += std::pow(read_le<float>(bytes, at), 2.0f);
    EXPECT_NEAR(length2, 1.0f, 1e-4f) << "normal of vertex " << v;
  }
  for (const auto& face : std::vector<std::vector<uint32_t>>{{0, 1, 2}, {4, 5, 3}, {6, 7, 8}}) {
    EXPECT_EQ(read_le<uint8_t>(bytes, at), 3);
    for (uint32_t index : face) EXPECT_EQ(read_le<uint32_t>(bytes, at), index);
  }
}

TEST(Cli, PoseObjHasOneGroupPerPrimitive) {
  test::TempDir dir;
  test::make_two_bone_model().write_gltf(dir / "m.gltf");
  const CommandResult pose = run("pose " + quoted(dir / "m.gltf") + " --method recomputed --out " +
                                 quoted(dir / "posed.obj"));
  ASSERT_EQ(pose.exit_code, 0) << pose.out;
  std::ifstream in(dir / "posed.obj");
  std::vector<std::string> groups, faces;
  std::size_t vertices = 0, normals = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("o ", 0) == 0) groups.push_back(line);
    if (line.rfind("v ", 0) == 0) ++vertices;
    if (line.rfind("vn ", 0) == 0) ++normals;
    if (line.rfind("f ", 0) == 0) faces.push_back(line);
  }
  EXPECT_EQ(groups, (std::vector<std::string>{"o quad", "o tri"}));
  EXPECT_EQ(vertices, 9u);  // the flat-shaded quad (no NORMAL): one vertex per corner
  EXPECT_EQ(normals, 9u);
  EXPECT_EQ(faces,
            (std::vector<std::string>{"f 1//1 2//2 3//3", "f 5//5 6//6 4//4", "f 7//7 8//8 9//9"}));
}

// `info` lines are "label value": read one as a number.
long info_value(const std::string& out, const std::string& label) {
  std::smatch match;
  if (!std::regex_search(out, match, std::regex("(^|\\n)" + label + " +([0-9]+)"))) return -1;
  return std::stol(match[2]);
}

TEST(Cli, InfoOnAGeneratedFile) {
  test::TempDir dir;
  test::ModelSpec spec;
  spec.indexed = false;
  test::make_two_bone_model(spec).write_gltf(dir / "soup.gltf");
  const CommandResult info = run("info " + quoted(dir / "soup.gltf"));
  ASSERT_EQ(info.exit_code, 0) << info.out;
  EXPECT_EQ(info_value(info.out, "meshes"), 2);
  EXPECT_EQ(info_value(info.out, "primitives"), 2);
  EXPECT_EQ(info_value(info.out, "vertices"), 9);  // 6 corners + 3
  EXPECT_EQ(info_value(info.out, "triangles"), 3);
  EXPECT_EQ(info_value(info.out, "skins"), 1);
  // The quad has no NORMAL: flat shaded, its 6 corners stay apart; the triangle keeps 3.
  EXPECT_NE(info.out.find("9 vertices welded into 9 surface points"), std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("no NORMAL: flat shaded (glTF 2.0)"), std::string::npos) << info.out;
  // Asked to smooth, the quad's 6 corners weld to its 4 distinct points.
  const CommandResult smooth = run("info --smooth-missing-normals " + quoted(dir / "soup.gltf"));
  EXPECT_NE(smooth.out.find("9 vertices welded into 7 surface points"), std::string::npos)
      << smooth.out;
  EXPECT_NE(info.out.find("not indexed"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("no NORMAL: flat-shaded as glTF 2.0 requires"), std::string::npos)
      << info.out;
}

TEST(Cli, InfoOnSharedModelsMatchesTheManifest) {
  if (!std::filesystem::is_directory(kModels))
    GTEST_SKIP() << "shared models folder " << kModels << " is absent";
  const CommandResult cesium = run("info " + quoted(kModels / "CesiumMan.glb"));
  ASSERT_EQ(cesium.exit_code, 0) << cesium.out;
  EXPECT_EQ(info_value(cesium.out, "vertices"), 3273);
  EXPECT_EQ(info_value(cesium.out, "triangles"), 4672);
  EXPECT_NE(cesium.out.find("skins        1 (joints: 19)"), std::string::npos) << cesium.out;
  // Its keys start at 1/24 s: info prints the clip's length, from 0, and where its keys start.
  EXPECT_NE(cesium.out.find("(unnamed)" + std::string(18, ' ') + "2.000 s  ("), std::string::npos)
      << cesium.out;
  EXPECT_NE(cesium.out.find("channels, first key at 0.042 s)"), std::string::npos) << cesium.out;
  const CommandResult fox = run("info " + quoted(kModels / "Fox.glb"));
  ASSERT_EQ(fox.exit_code, 0) << fox.out;
  EXPECT_EQ(info_value(fox.out, "vertices"), 1728);
  EXPECT_EQ(info_value(fox.out, "triangles"), 576);
  for (const char* line :
       {"Survey                     3.417 s", "Walk                       0.708 s",
        "Run                        1.158 s"})
    EXPECT_NE(fox.out.find(line), std::string::npos) << fox.out;
  EXPECT_NE(fox.out.find("1728 vertices welded into"), std::string::npos) << fox.out;
  const CommandResult robot = run("info " + quoted(kModels / "RobotExpressive.glb"));
  ASSERT_EQ(robot.exit_code, 0) << robot.out;
  EXPECT_EQ(info_value(robot.out, "meshes"), 14);
  EXPECT_EQ(info_value(robot.out, "primitives"), 19);
  EXPECT_EQ(info_value(robot.out, "vertices"), 7214);
  EXPECT_NE(robot.out.find("skins        2 (joints: 43, 43)"), std::string::npos) << robot.out;
  EXPECT_EQ(robot.out.find("morph targets ignored"), std::string::npos) << robot.out;
}

// Posing a real file at two times gives two different files.
TEST(Cli, PoseSharedModelAtTwoTimes) {
  if (!std::filesystem::is_directory(kModels))
    GTEST_SKIP() << "shared models folder " << kModels << " is absent";
  test::TempDir dir;
  std::string bytes[2];
  const char* times[2] = {"0.2", "0.5"};
  for (int i = 0; i < 2; ++i) {
    const auto out = dir / ("fox" + std::to_string(i) + ".ply");
    const CommandResult pose = run("pose " + quoted(kModels / "Fox.glb") + " --anim Walk --time " +
                                   times[i] + " --method eq2 --out " + quoted(out));
    ASSERT_EQ(pose.exit_code, 0) << pose.out;
    std::ifstream in(out, std::ios::binary);
    bytes[i].assign((std::istreambuf_iterator<char>(in)), {});
    EXPECT_NE(bytes[i].find("element vertex 1728\n"), std::string::npos);
  }
  // Same layout, different posed vertices (the header comments differ too; compare bodies).
  ASSERT_EQ(bytes[0].size(), bytes[1].size());
  const std::size_t body0 = bytes[0].find("end_header\n"), body1 = bytes[1].find("end_header\n");
  EXPECT_NE(bytes[0].substr(body0), bytes[1].substr(body1));
}

// The loader's limits as flags of every subcommand that loads a model (pose here).
TEST(Cli, OutsideUrisExitTwoUnlessAllowed) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "model");
  test::make_two_bone_model().write_gltf(dir / "model" / "m.gltf", "../outside.bin");
  const std::string pose = "pose " + quoted(dir / "model" / "m.gltf") + " --method exact --out ";
  const CommandResult refused = run(pose + quoted(dir / "refused.ply"));
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_NE(refused.out.find("buffer 0 uri '../outside.bin': '..' leaves the model's folder"),
            std::string::npos)
      << refused.out;
  // The library names the rule; the command line adds its option.
  EXPECT_NE(refused.out.find(" (--allow-outside-uris permits it)"), std::string::npos)
      << refused.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "refused.ply"));
  const CommandResult allowed = run(pose + quoted(dir / "allowed.ply") + " --allow-outside-uris");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "allowed.ply"));
}

TEST(Cli, MaxInputMbIsAPositiveIntegerAndLimitsDecodedData) {
  test::TempDir dir;
  test::GltfFile file = test::make_two_bone_model();
  file.add_accessor(-1, 0, test::kUnsignedByte, 1060000, "SCALAR");  // just over 1 MB of zeros
  file.write_gltf(dir / "m.gltf");
  const std::string pose = "pose " + quoted(dir / "m.gltf") + " --method exact --out " +
                           quoted(dir / "o.ply") + " --max-input-mb ";
  for (const char* bad : {"0", "many"}) {
    const CommandResult result = run(pose + bad);
    EXPECT_EQ(result.exit_code, 2) << bad << ": " << result.out;
    EXPECT_NE(result.out.find("--max-input-mb"), std::string::npos) << result.out;
  }
  const CommandResult over = run(pose + "1");
  EXPECT_EQ(over.exit_code, 2) << over.out;
  EXPECT_NE(over.out.find("the accessors declare 1060343 bytes of decoded data, more than the "
                          "limit of 1 MB (--max-input-mb)"),
            std::string::npos)
      << over.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
  const CommandResult within = run(pose + "2");
  EXPECT_EQ(within.exit_code, 0) << within.out;
}

TEST(Cli, DeepJsonAndDeclaredGigabytesExitTwo) {
  test::TempDir dir;
  std::ofstream(dir / "deep.gltf")
      << "{\"asset\":{\"version\":\"2.0\"},\"extras\":" << std::string(100000, '[')
      << std::string(100000, ']') << "}";
  const CommandResult deep = run("info " + quoted(dir / "deep.gltf"));
  EXPECT_EQ(deep.exit_code, 2) << deep.out;
  EXPECT_NE(deep.out.find("JSON nested deeper than 128 levels"), std::string::npos) << deep.out;
  std::ofstream(dir / "zeros.gltf")
      << R"({"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":16777216,)"
      << R"("type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
      << R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})";
  const CommandResult zeros = run("info " + quoted(dir / "zeros.gltf"));
  EXPECT_EQ(zeros.exit_code, 2) << zeros.out;
  EXPECT_NE(zeros.out.find("bytes of zeros (accessors without a bufferView)"), std::string::npos)
      << zeros.out;
}

TEST(Cli, InfoShowsTheNoteOfATextureThatCannotBeDecoded) {
  test::TempDir dir;
  test::GltfFile file = test::make_two_bone_model();
  const std::string webp("RIFF\x1a\0\0\0WEBPVP8 ", 16);
  file.doc["images"] = {
      {{"bufferView", file.add_view(webp.data(), webp.size())}, {"mimeType", "image/webp"}}};
  file.doc["textures"] = {{{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}}};
  file.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  file.doc["meshes"][0]["primitives"][0]["material"] = 0;
  file.doc["extensionsUsed"] = {"EXT_texture_webp"};
  file.write_gltf(dir / "webp.gltf");
  const CommandResult info = run("info " + quoted(dir / "webp.gltf"));
  EXPECT_EQ(info.exit_code, 0) << info.out;
  EXPECT_NE(info.out.find("warning: material 0: base color texture 0 could not be decoded (image "
                          "0 (image/webp): unknown image type): base colour factor used"),
            std::string::npos)
      << info.out;
}

TEST(Cli, InfoListsEveryExtensionRequiredOrNotAndWhetherItIsRead) {
  test::TempDir dir;
  test::GltfFile file = test::make_two_bone_model();
  file.doc["extensionsUsed"] = {"KHR_materials_unlit", "KHR_texture_transform"};
  file.doc["extensionsRequired"] = {"KHR_materials_unlit"};
  file.write_gltf(dir / "used.gltf");
  const CommandResult info = run("info " + quoted(dir / "used.gltf"));
  EXPECT_EQ(info.exit_code, 0) << info.out;
  EXPECT_NE(info.out.find("extensions   KHR_materials_unlit (required, not read), "
                          "KHR_texture_transform (read)"),
            std::string::npos)
      << info.out;
  // A required one that may change the geometry: refused by name, before any facts.
  file.doc["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  file.doc["extensionsRequired"] = {"EXT_mesh_gpu_instancing"};
  file.write_gltf(dir / "required.gltf");
  const CommandResult refused = run("info " + quoted(dir / "required.gltf"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.out.find("requires EXT_mesh_gpu_instancing, which skinray cannot read"),
            std::string::npos)
      << refused.out;
  EXPECT_EQ(refused.out.find("vertices"), std::string::npos) << refused.out;
}

}  // namespace
}  // namespace skinray
