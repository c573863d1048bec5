// Inputs that pass the loader but used to break what comes after it (issue 25): numbers that
// became infinite floats or wrapped integers, characters too large to trace (exit 134 from
// Embree's assertion before), load warnings no drawing command showed, blank images, escape
// sequences in names. Each is exit 2 with a message, or inside `check` one failed case.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"
#include "tests/scenes/gltf_model.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// The two-bone model under one more root node with `transform` (e.g. {"scale", [s, s, s]}).
GltfFile under_root(GltfFile file, const nlohmann::json& transform) {
  nlohmann::json root = transform;
  root["name"] = "world";
  root["children"] = file.doc["scenes"][0]["nodes"];
  file.doc["nodes"].push_back(root);
  file.doc["scenes"][0]["nodes"] = nlohmann::json::array({file.doc["nodes"].size() - 1});
  return file;
}

// One rigid triangle primitive of `mode` with these positions.
GltfFile triangle_model(const std::vector<float>& positions, int mode = 4) {
  GltfFile file;
  nlohmann::json primitive = nlohmann::json::object();
  primitive["attributes"]["POSITION"] = file.add_data(positions, kFloat, "VEC3");
  primitive["mode"] = mode;
  nlohmann::json mesh = nlohmann::json::object();
  mesh["primitives"] = nlohmann::json::array({primitive});
  file.doc["meshes"] = nlohmann::json::array({mesh});
  nlohmann::json node = {{"name", "n"}, {"mesh", 0}};
  file.doc["nodes"] = nlohmann::json::array({node});
  nlohmann::json scene = nlohmann::json::object();
  scene["nodes"] = nlohmann::json::array({0});
  file.doc["scenes"] = nlohmann::json::array({scene});
  file.doc["scene"] = 0;
  return file;
}

fs::path write(GltfFile file, const fs::path& path) {
  file.write_gltf(path);
  return path;
}

// Exit 2, `message` in what it printed, and no new file in `folder`.
void expect_refused(const std::string& arguments, const fs::path& folder,
                    const std::string& message) {
  const CliRun run = run_skinray(arguments, {.watch_folder = folder});
  EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.all();
  EXPECT_NE(run.all().find(message), std::string::npos) << arguments << "\n" << run.all();
  EXPECT_TRUE(run.new_files.empty()) << arguments << ": wrote " << run.new_files.front();
}

TEST(Reliability, NumbersBeyondFloatRangeAreRefusedWhereTheyAreParsed) {
  const fs::path folder = fresh_test_folder();
  const std::string out = " -o " + (folder / "x.png").string();
  const std::string small = " --scene arm --resolution 8 --size 32x24 --spp 1";
  for (const std::string& command :
       {"render" + small + " --azimuth 1e39" + out, "compare" + small + " --azimuth 1e39" + out,
        "render" + small + " --key 1e39" + out, "render" + small + " --background 1e39,0,0" + out,
        "report" + small + " --azimuth 1e39 -o " + (folder / "r").string(),
        "turntable" + small + " --frames 2 --orbit 1e39 -o " + (folder / "t").string()})
    expect_refused(command, folder, "must be a finite number within float range: 1e39");
}

TEST(Reliability, ACharacterTooLargeToTraceIsExitTwoInEveryCommand) {
  const fs::path models = fresh_test_folder(), folder = fresh_folder("too_large_outputs");
  const fs::path scaled =
      write(under_root(make_two_bone_model(), {{"scale", {1e15, 1e15, 1e15}}}), models / "s.gltf");
  const fs::path huge =
      write(triangle_model({-3.4e38f, 0, 0, 3.4e38f, 0, 0, 0, 3.4e38f, 0}), models / "huge.gltf");
  for (const fs::path& model : {scaled, huge}) {
    const std::string m = model.string() + " --size 32x24 --spp 1 ";
    for (const std::string& command :
         {"render " + m + "-o " + (folder / "x.png").string(),
          "compare " + m + "-o " + (folder / "x.png").string(),
          "compare " + m + "--skinning lbs,dqs -o " + (folder / "x.png").string(),
          "turntable " + m + "--frames 2 -o " + (folder / "t").string(),
          "report " + m + "-o " + (folder / "r").string()})
      expect_refused(command, folder, "more than the ray tracer holds (1e12)");
  }
  EXPECT_TRUE(files_in(folder).empty()) << "no report's temporary folder is left behind";
}

TEST(Reliability, CheckFailsOnlyTheCaseThatCannotBeTracedAndWritesItsJunit) {
  const fs::path folder = fresh_test_folder();
  write(under_root(make_two_bone_model(), {{"scale", {1e15, 1e15, 1e15}}}), folder / "big.gltf");
  std::ofstream(folder / "spec.json") << R"({"expected_folder": "expected",
    "defaults": {"size": "32x24", "spp": 1},
    "cases": [{"name": "arm", "scene": "arm"},
              {"name": "big", "model": "big.gltf"}]})";
  const fs::path junit = folder / "junit.xml";
  const CliRun run = run_skinray("check " + (folder / "spec.json").string() + " --update --junit " +
                                 junit.string());
  EXPECT_EQ(run.exit_code, 1) << run.all();
  EXPECT_NE(run.out.find("UPDATED arm"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("FAIL big: cannot render: "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("more than the ray tracer holds"), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(folder / "expected" / "arm.png"));
  ASSERT_TRUE(fs::exists(junit));
  const std::string xml = read_file(junit);
  EXPECT_EQ(count(xml, "<testcase "), 2u) << xml;
  EXPECT_EQ(count(xml, "<failure "), 1u) << xml;
}

TEST(Reliability, LoadWarningsReachEveryCommandOnceAndEveryJson) {
  const fs::path folder = fresh_test_folder();
  GltfFile file = make_two_bone_model();
  // A LINES primitive beside the triangles: skinray ignores it, and says so.
  nlohmann::json lines = file.doc["meshes"][1]["primitives"][0];
  lines["mode"] = 1;
  lines.erase("indices");
  file.doc["meshes"][1]["primitives"].push_back(lines);
  const std::string model = write(file, folder / "lines.gltf").string();
  const std::string warning = "skinray: warning: " + model + ": ";
  const std::string small = model + " --size 32x24 --spp 1 ";
  const std::vector<std::string> commands = {
      "render " + small + "-o " + (folder / "r.png").string(),
      "compare " + small + "-o " + (folder / "c.png").string(),
      "turntable " + small + "--frames 2 -o " + (folder / "t").string(),
      "report " + small + "--turntable-frames 0 -o " + (folder / "report").string(),
      "stats " + model + " --json",
      "pose " + model + " --method exact --out " + (folder / "p.ply").string()};
  for (const std::string& command : commands) {
    const CliRun run = run_skinray(command);
    ASSERT_EQ(run.exit_code, 0) << command << "\n" << run.all();
    EXPECT_EQ(count(run.err, warning), 1u) << command << "\n" << run.err;
    EXPECT_NE(run.err.find("mode 1 (not triangles) ignored"), std::string::npos) << run.err;
    const CliRun quiet = run_skinray(command + " --quiet");
    ASSERT_EQ(quiet.exit_code, 0) << quiet.all();
    EXPECT_EQ(quiet.err.find("warning"), std::string::npos) << command << "\n" << quiet.err;
    if (command.starts_with("stats")) {
      const nlohmann::json doc = nlohmann::json::parse(run.out);
      ASSERT_EQ(doc["warnings"].size(), 1u) << doc["warnings"];
      EXPECT_NE(doc["warnings"][0].get<std::string>().find("not triangles"), std::string::npos);
    }
  }
  for (const fs::path& json :
       {folder / "c.json", folder / "t" / "turntable.json", folder / "report" / "stats.json"}) {
    const nlohmann::json doc = nlohmann::json::parse(read_file(json));
    ASSERT_EQ(doc["warnings"].size(), 1u) << json;
    EXPECT_NE(doc["warnings"][0].get<std::string>().find("mode 1"), std::string::npos);
  }
  // Two cases of the character posed apart (two skinning models): its warnings once.
  std::ofstream(folder / "spec.json") << R"({"defaults": {"model": "lines.gltf", "size": "32x24",
    "spp": 1}, "cases": [{"name": "lines"}, {"name": "lines_dqs", "skinning": "dqs"}]})";
  const CliRun check = run_skinray("check " + (folder / "spec.json").string() + " --update");
  EXPECT_EQ(check.exit_code, 0) << check.all();
  EXPECT_EQ(count(check.err, "skinray: warning: "), 1u) << check.err;
}

TEST(Reliability, AModelWithoutTrianglesIsExitTwoNotABlankImageOrZeroStatistics) {
  const fs::path models = fresh_test_folder(), folder = fresh_folder("no_triangles_outputs");
  const std::string points =
      write(triangle_model({0, 0, 0, 1, 0, 0, 0, 1, 0}, /*mode=POINTS*/ 0), models / "p.gltf")
          .string();
  // One triangle of zero area: nothing a ray can hit either.
  const std::string flat =
      write(triangle_model({0, 0, 0, 1, 1, 1, 2, 2, 2}), models / "flat.gltf").string();
  for (const std::string& model : {points, flat})
    for (const std::string& command :
         {"render " + model + " -o " + (folder / "x.png").string(),
          "compare " + model + " -o " + (folder / "x.png").string(),
          "turntable " + model + " --frames 2 -o " + (folder / "t").string(),
          "stats " + model + " --json"})
      expect_refused(command, folder, "no triangles");
}

TEST(Reliability, IntegersThatWouldWrapAreRefused) {
  const fs::path folder = fresh_test_folder();
  expect_refused("render --scene arm --size 4294967297x1 -o " + (folder / "x.png").string(), folder,
                 "--size 4294967297x1: expected WIDTHxHEIGHT");
  expect_refused(
      "turntable --scene arm --frames 4 --range 0-4294967296 -o " + (folder / "t").string(), folder,
      "--range '0-4294967296'");
  std::ofstream(folder / "spec.json")
      << R"({"cases": [{"name": "a", "scene": "arm", "size": "4294967297x1"}]})";
  expect_refused("check " + (folder / "spec.json").string(), folder, "size: --size 4294967297x1");
  std::ofstream(folder / "spp.json")
      << R"({"cases": [{"name": "a", "scene": "arm", "spp": 18446744073709551615}]})";
  expect_refused("check " + (folder / "spp.json").string(), folder, "spp: 18446744073709551615");

  // glTF indices at and above 2^32 would alias valid ones: POSITION 2^32 + 3 is accessor 3.
  GltfFile position = make_two_bone_model();
  position.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = (1ull << 32) + 3;
  write(position, folder / "position.gltf");
  GltfFile scene = make_two_bone_model();
  scene.doc["scene"] = 1ull << 32;
  write(scene, folder / "scene.gltf");
  GltfFile child = make_two_bone_model();
  child.doc["nodes"][1]["children"][1] = (1ull << 32) + 2;
  write(child, folder / "child.gltf");
  for (const auto& [file, where] :
       {std::pair{"position.gltf", "meshes[0].primitives[0].attributes.POSITION: 4294967299"},
        std::pair{"scene.gltf", "scene: 4294967296"},
        std::pair{"child.gltf", "nodes[1].children[1]: 4294967298"}})
    expect_refused("info " + (folder / file).string(), folder,
                   where + std::string(" is outside the 32-bit range"));
  GltfFile sparse = make_two_bone_model();
  sparse.accessor(0)["sparse"] = {
      {"count", (1ull << 32) + 1},
      {"indices", {{"bufferView", 0}, {"componentType", kUnsignedShort}}},
      {"values", {{"bufferView", 0}}}};
  write(sparse, folder / "sparse.gltf");
  expect_refused("info " + (folder / "sparse.gltf").string(), folder,
                 "accessors[0].sparse.count: 4294967297 is outside the 32-bit range");
  // Large integers where glTF holds numbers are numbers: a translation of 5e9 loads.
  GltfFile far = make_two_bone_model();
  far.doc["nodes"][1]["translation"] = {5000000000ull, 0, 0};
  write(far, folder / "far.gltf");
  const CliRun far_run = run_skinray("info " + (folder / "far.gltf").string());
  EXPECT_EQ(far_run.exit_code, 0) << far_run.all();
  // Values inside extras are the file's own: left alone.
  GltfFile extras = make_two_bone_model();
  extras.doc["nodes"][1]["extras"]["mesh"] = 1ull << 40;
  extras.doc["nodes"][1]["extras"]["children"] = nlohmann::json::array({1ull << 33});
  write(extras, folder / "extras.gltf");
  const CliRun run = run_skinray("info " + (folder / "extras.gltf").string());
  EXPECT_EQ(run.exit_code, 0) << run.all();
}

TEST(Reliability, EscapeSequencesInNamesArePrintedAsText) {
  const fs::path folder = fresh_test_folder();
  GltfFile file = make_two_bone_model();
  file.doc["nodes"][1]["name"] = "upper\x1b]0;retitled\x07\x1b[31mred";
  file.doc["meshes"][0]["name"] =
      "quad\x1b[2J\xc2\x9b"
      "1m";  // ESC [ 2 J, then C1 CSI
  const std::string model = write(file, folder / "names.gltf").string();
  const CliRun info = run_skinray("info " + model);
  ASSERT_EQ(info.exit_code, 0) << info.all();
  EXPECT_NE(info.out.find("quad\\x1b[2J\\x9b1m"), std::string::npos) << info.out;
  const CliRun stats = run_skinray("stats " + model + " --by-joint");
  ASSERT_EQ(stats.exit_code, 0) << stats.all();
  EXPECT_NE(stats.out.find("upper\\x1b]0;retitled\\x07\\x1b[31mred"), std::string::npos)
      << stats.out;
  for (const CliRun* run : {&info, &stats}) {
    const std::string all = run->all();
    EXPECT_EQ(all.find('\x1b'), std::string::npos);
    EXPECT_EQ(all.find('\x07'), std::string::npos);
    EXPECT_EQ(all.find("\xc2\x9b"), std::string::npos);
  }
}

TEST(Reliability, SmallOnes) {
  const fs::path folder = fresh_test_folder();
  // report -o . would do all the work, then fail to rename the working folder: refused first.
  const CliRun dot = run_skinray("report --scene arm --resolution 8 -o .",
                                 {.working_directory = folder, .watch_folder = folder});
  EXPECT_EQ(dot.exit_code, 2) << dot.all();
  EXPECT_NE(dot.err.find("cannot write a folder over '.'"), std::string::npos) << dot.err;
  EXPECT_TRUE(dot.new_files.empty());
  EXPECT_EQ(dot.err.find("time:"), std::string::npos) << "refused before any work";
  // A file without animations says so.
  const std::string model = write(make_two_bone_model(), folder / "m.gltf").string();
  const CliRun anim =
      run_skinray("render " + model + " --anim walk -o " + (folder / "x.png").string());
  EXPECT_EQ(anim.exit_code, 2);
  EXPECT_NE(anim.err.find("--anim walk: the file has no animations"), std::string::npos)
      << anim.err;
  // A GLB whose JSON chunk length is short: the JSON chunk is named, not the BIN chunk.
  std::vector<uint8_t> glb = make_two_bone_model().glb_bytes();
  const uint32_t json_length = glb[12] | glb[13] << 8 | glb[14] << 16 | uint32_t(glb[15]) << 24;
  const uint32_t short_length = json_length - 16;
  for (int i = 0; i < 4; ++i) glb[12 + i] = uint8_t(short_length >> (8 * i));
  std::ofstream(folder / "short.glb", std::ios::binary)
      .write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
  const CliRun short_json = run_skinray("info " + (folder / "short.glb").string());
  EXPECT_EQ(short_json.exit_code, 2);
  EXPECT_NE(short_json.err.find("JSON chunk"), std::string::npos) << short_json.err;
  EXPECT_EQ(short_json.err.find("BIN chunk"), std::string::npos) << short_json.err;
}

}  // namespace
}  // namespace skinray::test
