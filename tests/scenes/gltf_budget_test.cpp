// Small files must not take minutes or gigabytes: the budget of decoded data (checked before
// decoding), the JSON nesting limit, and node chains loaded in linear time. Each case runs in
// a child process whose time and peak memory the test bounds (generously: < 2 s, < 1 GB).
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "tests/scenes/child_process.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace {

using test::GltfFile;
using test::TempDir;

constexpr std::size_t kMegabyte = std::size_t{1} << 20;

void write_json(const std::filesystem::path& path, const nlohmann::json& doc) {
  std::ofstream(path) << doc.dump();
}

// `accessors` accessors of 2^24 VEC3 floats without a bufferView (zeros), each the POSITION of
// one primitive: a few hundred bytes that declare 192 MB each.
nlohmann::json zero_filled_file(int accessors) {
  nlohmann::json doc = {{"asset", {{"version", "2.0"}}}};
  for (int a = 0; a < accessors; ++a) {
    doc["accessors"].push_back({{"componentType", 5126}, {"count", 1 << 24}, {"type", "VEC3"}});
    doc["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", a}}}}}}});
    doc["nodes"].push_back({{"mesh", a}});
    doc["scenes"][0]["nodes"].push_back(a);
  }
  return doc;
}

constexpr double kMaxSeconds = test::kBoundedLoadSeconds;
constexpr long kMaxMegabytes = test::kBoundedLoadMegabytes;

void expect_bounded(const test::ChildRun& run) {
  EXPECT_EQ(run.signal, 0) << "killed by signal " << run.signal;
  EXPECT_LT(run.seconds, kMaxSeconds);
  EXPECT_LT(run.max_rss_mb, kMaxMegabytes);
}

TEST(GltfBudget, ZeroFilledAccessorsAreRefusedQuicklyAndSmall) {
  TempDir dir;
  for (int accessors : {1, 4, 16}) {
    const auto path = dir / ("zeros" + std::to_string(accessors) + ".gltf");
    write_json(path, zero_filled_file(accessors));
    const std::size_t size = std::filesystem::file_size(path);
    const test::ChildRun run = test::run_in_child([&] { load_gltf(path); });
    expect_bounded(run);
    EXPECT_EQ(run.exit_code, 2) << run.message;
    const std::string declared = path.string() + ": the accessors declare " +
                                 std::to_string(accessors * (std::size_t{12} << 24)) + " bytes";
    if (accessors == 16) {  // 3 GB: over the default limit of decoded data first
      EXPECT_EQ(run.message, declared + " of decoded data, more than the limit of 1024 MB");
      continue;
    }
    EXPECT_EQ(run.message, path.string() + ": the accessors declare " +
                               std::to_string(accessors * (std::size_t{12} << 24)) +
                               " bytes of zeros (accessors without a bufferView), more than 64 "
                               "times the file and its buffers (" +
                               std::to_string(size) + " bytes) plus 1 MB");
  }
}

// The two-bone model plus one unused accessor of `count` unsigned bytes without a bufferView.
GltfFile with_zero_bytes(std::size_t count) {
  GltfFile file = test::make_two_bone_model();
  file.add_accessor(-1, 0, test::kUnsignedByte, count, "SCALAR");
  return file;
}

// Zeros up to 64 times the file plus 1 MB load; one byte more is refused.
TEST(GltfBudget, ZerosUpToTheRuleLoadAndOneByteMoreIsRefused) {
  TempDir dir;
  const auto path = dir / "zeros.gltf";
  with_zero_bytes(1000000).write_gltf(path);  // 7 digits, as the counts below
  const std::size_t limit = 64 * std::filesystem::file_size(path) + kMegabyte;
  ASSERT_TRUE(limit >= 1000000 && limit + 1 <= 9999999);
  with_zero_bytes(limit).write_gltf(path);
  EXPECT_EQ(load_gltf(path).parts.size(), 2u);
  with_zero_bytes(limit + 1).write_gltf(path);
  EXPECT_THROW(load_gltf(path), InputError);
}

// The two-bone model's accessors by hand: quad positions 4 x 12 bytes, joints 4 x 4 (u8),
// weights 4 x 16, indices 6 x 2; triangle positions and normals 3 x 12 each, indices 3 x 1;
// inverse binds 2 x 64.
constexpr std::size_t kTwoBoneBytes = 48 + 16 + 64 + 12 + 36 + 36 + 3 + 128;

TEST(GltfBudget, DecodedDataOverTheLimitIsRefusedBeforeDecoding) {
  TempDir dir;
  const auto path = dir / "m.gltf";
  test::make_two_bone_model().write_gltf(path);
  GltfLoadOptions options;
  options.max_input_bytes = kTwoBoneBytes;
  EXPECT_EQ(load_gltf(path, options).parts.size(), 2u);
  options.max_input_bytes = kTwoBoneBytes - 1;
  try {
    load_gltf(path, options);
    FAIL() << "loaded over the limit";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": the accessors declare " +
                                         std::to_string(kTwoBoneBytes) +
                                         " bytes of decoded data, more than the limit of " +
                                         std::to_string(kTwoBoneBytes - 1) + " bytes");
  }
}

// A mesh is read once per node that instances it: the reads count, not just the accessors.
TEST(GltfBudget, EveryInstanceCountsAgainstTheLimit) {
  TempDir dir;
  const auto path = dir / "instances.gltf";
  GltfFile file = test::make_two_bone_model();
  constexpr int kInstances = 10;
  for (int i = 0; i < kInstances; ++i) {
    file.doc["nodes"].push_back({{"mesh", 1}});
    file.doc["scenes"][0]["nodes"].push_back(file.doc["nodes"].size() - 1);
  }
  file.write_gltf(path);
  constexpr std::size_t kTriangleBytes = 36 + 36 + 3;
  GltfLoadOptions options;
  options.max_input_bytes = kTwoBoneBytes + kInstances * kTriangleBytes;
  EXPECT_EQ(load_gltf(path, options).parts.size(), 2u + kInstances);
  options.max_input_bytes -= 1;
  try {
    load_gltf(path, options);
    FAIL() << "loaded over the limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh 1 'tri' primitive 0 indices (accessor 6) brings "
                                         "the data read to " +
                                         std::to_string(options.max_input_bytes + 1) +
                                         " bytes of decoded data"),
              std::string::npos)
        << e.what();
  }
}

TEST(GltfBudget, TheDefaultLimitIs1024Megabytes) {
  EXPECT_EQ(GltfLoadOptions{}.max_input_bytes, 1024 * kMegabyte);
}

// Writes the model with node 0's `extras` holding `levels` nested arrays; the JSON's depth is
// then levels + 3 (the document, the "nodes" array, the node).
void write_nested_extras(const std::filesystem::path& path, int levels) {
  GltfFile file = test::make_two_bone_model();
  file.doc["nodes"][0]["extras"] = "NESTED";
  file.write_gltf(path);
  std::ifstream in(path);
  std::string json((std::istreambuf_iterator<char>(in)), {});
  json.replace(json.find("\"NESTED\""), 8, std::string(levels, '[') + std::string(levels, ']'));
  std::ofstream(path) << json;
}

TEST(GltfBudget, DeeplyNestedJsonIsRefusedWithoutCrashing) {
  TempDir dir;
  const auto path = dir / "deep.gltf";
  write_nested_extras(path, 200000);
  const test::ChildRun run = test::run_in_child([&] { load_gltf(path); });
  expect_bounded(run);
  EXPECT_EQ(run.exit_code, 2) << run.message;
  EXPECT_EQ(run.message,
            path.string() + ": JSON nested deeper than 128 levels (arrays and objects) is refused");
}

TEST(GltfBudget, NestingOf128LevelsLoadsAnd129IsRefused) {
  TempDir dir;
  const auto path = dir / "nested.gltf";
  write_nested_extras(path, 125);
  EXPECT_EQ(load_gltf(path).parts.size(), 2u);
  write_nested_extras(path, 126);
  EXPECT_THROW(load_gltf(path), InputError);
}

TEST(GltfBudget, DeeplyNestedGlbJsonIsRefused) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  nlohmann::json deep = nlohmann::json::array();
  for (int level = 0; level < 200; ++level) deep = nlohmann::json::array({deep});
  file.doc["extras"] = deep;
  file.write_glb(dir / "deep.glb");
  EXPECT_THROW(load_gltf(dir / "deep.glb"), InputError);
}

// A chain of nodes, each the only child of the one before, the last holding the triangle.
TEST(GltfBudget, LongNodeChainLoadsInLinearTime) {
  TempDir dir;
  constexpr int kNodes = 50000;  // 4 s before (quadratic), 0.3 s after
  GltfFile file = test::make_two_bone_model();
  nlohmann::json nodes = file.doc["nodes"];
  for (int i = 0; i < kNodes; ++i) {
    nlohmann::json node = nlohmann::json::object();
    if (i + 1 < kNodes)
      node["children"] = {4 + i + 1};
    else
      node["mesh"] = 1;
    nodes.push_back(std::move(node));
  }
  file.doc["nodes"] = std::move(nodes);
  file.doc["scenes"][0]["nodes"].push_back(4);
  const auto path = dir / "chain.gltf";
  file.write_gltf(path);
  const test::ChildRun run = test::run_in_child([&] {
    const Character c = load_gltf(path);
    for (int i = 5; i < 4 + kNodes; ++i)
      if (c.nodes[i].parent != i - 1) throw std::runtime_error("wrong parent");
    if (c.parts.size() != 3 || c.parts[2].node != 3 + kNodes)
      throw std::runtime_error("wrong parts");
  });
  expect_bounded(run);
  EXPECT_EQ(run.exit_code, 0) << run.message;
}

TEST(GltfBudget, ParentCycleIsStillAnError) {
  TempDir dir;
  GltfFile file = test::make_two_bone_model();
  file.doc["nodes"].push_back({{"children", {5}}});
  file.doc["nodes"].push_back({{"children", {6}}});
  file.doc["nodes"].push_back({{"children", {4}}});
  file.write_gltf(dir / "cycle.gltf");
  try {
    load_gltf(dir / "cycle.gltf");
    FAIL() << "a cycle loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "cycle.gltf").string() + ": node 4 is part of a cycle");
  }
}

}  // namespace
}  // namespace skinray
