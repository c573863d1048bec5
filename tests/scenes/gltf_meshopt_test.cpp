// EXT_meshopt_compression: files made with meshoptimizer's encoder decode to the uncompressed
// model exactly; the committed gltfpack and gltf-transform variants of built-ins, and CesiumMan
// through gltfpack at test time, pose as their originals within the quantization's error;
// corrupt streams are InputErrors naming the file and the bufferView, in bounded memory.
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "tests/scenes/child_process.h"
#include "tests/scenes/meshopt_bad_inputs.h"
#include "tests/scenes/meshopt_variant.h"

namespace skinray {
namespace {

const std::filesystem::path kCompressedData =
    std::filesystem::path(SKINRAY_SOURCE_DIR) / "tests/data/compressed";
const std::filesystem::path kSharedModels = SKINRAY_SHARED_MODELS;

// The quad's indices as TRIANGLES (the index codec) and as INDICES (the index sequence codec).
class MeshoptIndexMode : public ::testing::TestWithParam<std::string> {};

TEST_P(MeshoptIndexMode, TwoBoneModelDecodesToTheUncompressedModelExactly) {
  test::TempDir dir;
  test::make_two_bone_model().write_gltf(dir / "plain.gltf");
  test::MeshoptFile compressed =
      test::compress_with_meshopt(test::make_two_bone_model(), GetParam());
  EXPECT_EQ(compressed.extension(test::kMeshoptIndexView)["mode"], GetParam());
  // POSITION, JOINTS_0, WEIGHTS_0, the quad's indices (TRIANGLES), the rigid triangle's
  // positions and normals, the inverse bind matrices; the 8-bit indices stay uncompressed.
  EXPECT_EQ(compressed.compressed_views, (std::vector<int>{0, 1, 2, 3, 4, 5, 7}));
  compressed.write_glb(dir / "meshopt.glb");
  const Character plain = load_gltf(dir / "plain.gltf");
  const Character decoded = load_gltf(dir / "meshopt.glb");
  ASSERT_EQ(decoded.parts.size(), plain.parts.size());
  for (std::size_t p = 0; p < plain.parts.size(); ++p) {
    const RestMesh &a = plain.parts[p].mesh, &b = decoded.parts[p].mesh;
    EXPECT_EQ(b.positions, a.positions) << "part " << p;
    EXPECT_EQ(b.normals, a.normals) << "part " << p;
    EXPECT_EQ(b.triangles, a.triangles) << "part " << p;
    EXPECT_EQ(b.joints, a.joints) << "part " << p;
    EXPECT_EQ(b.weights, a.weights) << "part " << p;
  }
  EXPECT_EQ(decoded.skins.at(0).inverse_bind, plain.skins.at(0).inverse_bind);
  for (const std::string& note : decoded.notes)
    EXPECT_EQ(note.find("EXT_meshopt_compression"), note.npos) << note;  // supported: no note
}

INSTANTIATE_TEST_SUITE_P(Modes, MeshoptIndexMode, ::testing::Values("TRIANGLES", "INDICES"),
                         [](const auto& info) { return info.param; });

class MeshoptBadInput : public ::testing::TestWithParam<test::BadInput> {};

// In a child capped at 512 MB: a stream that declares gigabytes fails by the budget, not by
// allocation, and none crashes.
TEST_P(MeshoptBadInput, IsAnInputErrorNamingFileAndBufferViewInBoundedMemory) {
  const test::BadInput& bad = GetParam();
  test::TempDir dir;
  const std::filesystem::path path = dir / bad.file;
  bad.write(path);
  const test::ChildRun run = test::run_in_child([&] { load_gltf(path); }, 512);
  EXPECT_EQ(run.exit_code, 2) << run.message << " (signal " << run.signal << ")";
  EXPECT_NE(run.message.find(path.string()), std::string::npos) << run.message;
  EXPECT_NE(run.message.find(bad.problem), std::string::npos)
      << "expected '" << bad.problem << "' in: " << run.message;
  EXPECT_LT(run.max_rss_mb, 256) << run.message;
}

INSTANTIATE_TEST_SUITE_P(Loader, MeshoptBadInput, ::testing::ValuesIn(test::meshopt_bad_inputs()),
                         [](const auto& info) { return info.param.name; });

// The committed variants (regenerate_meshopt.sh): built-in, its resolution, the variant.
struct BuiltinVariant {
  std::string builtin;
  int resolution;
  std::string file;
};

void PrintTo(const BuiltinVariant& v, std::ostream* out) {
  *out << v.file;
}

class MeshoptBuiltinVariant : public ::testing::TestWithParam<BuiltinVariant> {};

TEST_P(MeshoptBuiltinVariant, PosesAsTheBuiltinWithinQuantizationError) {
  const BuiltinVariant& v = GetParam();
  const Character original = make_builtin_character(v.builtin, v.resolution);
  const Character variant = load_gltf(kCompressedData / v.file);
  ASSERT_FALSE(variant.animations.empty());
  ASSERT_TRUE(original.showcase_time.has_value());
  const test::VariantFigures f =
      test::expect_variant_poses_as_original(original, variant, 0, *original.showcase_time);
  RecordProperty("posed_error", std::to_string(f.posed_error));
  std::printf(
      "%s: rest %.3g (step %.3g), weights %.3g (step %.3g), posed %.3g (tolerance "
      "up to %.3g, worst ratio %.3g), normals %.3g rad (tolerance %.3g)\n",
      v.file.c_str(), f.position_error, f.position_step, f.weight_error, f.weight_step,
      f.posed_error, f.posed_tolerance, f.posed_ratio, f.normal_error, f.normal_tolerance);
  const double mean = test::expect_stats_agree(original, variant, 0, *original.showcase_time);
  std::printf("%s: stats means within %.3g degrees\n", v.file.c_str(), mean);
}

INSTANTIATE_TEST_SUITE_P(Committed, MeshoptBuiltinVariant,
                         ::testing::Values(BuiltinVariant{"arm", 16, "meshopt_arm_gltfpack.glb"},
                                           BuiltinVariant{"arms", 16, "meshopt_arms_gltfpack.glb"},
                                           BuiltinVariant{"arm", 16,
                                                          "meshopt_arm_gltf_transform.glb"}),
                         [](const auto& info) {
                           std::string name = info.param.file.substr(0, info.param.file.size() - 4);
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

// gltfpack from the environment (SKINRAY_GLTFPACK) or where .ci/run installs it.
std::filesystem::path gltfpack() {
  if (const char* set = std::getenv("SKINRAY_GLTFPACK")) return set;
  return std::filesystem::path(SKINRAY_BINARY_DIR) / "npmtools/node_modules/.bin/gltfpack";
}

// gltfpack's options: -cc (every filter: OCTAHEDRAL normals, QUATERNION rotations, EXPONENTIAL
// translations and scales) and -cf (a fallback buffer with the uncompressed data, in its own
// .fallback.bin: read, but the compressed streams are decoded).
class MeshoptShared : public ::testing::TestWithParam<std::string> {};

TEST_P(MeshoptShared, CesiumManThroughGltfpackPosesAsTheOriginal) {
  const std::string option = GetParam();
  const std::filesystem::path original_file = kSharedModels / "CesiumMan.glb";
  if (!std::filesystem::exists(original_file))
    GTEST_SKIP() << original_file << " is absent; the shared-model meshopt test is skipped";
  if (::access(gltfpack().c_str(), X_OK) != 0)
    GTEST_SKIP() << "gltfpack is not at " << gltfpack()
                 << " (.ci/run installs it; or set SKINRAY_GLTFPACK); test skipped";
  // Into the build folder: the shared models are not copied into the repository.
  const std::filesystem::path out =
      std::filesystem::path(SKINRAY_BINARY_DIR) /
      ("meshopt_variants/meshopt_CesiumMan_" + option.substr(1) + ".glb");
  std::filesystem::create_directories(out.parent_path());
  const std::string command = gltfpack().string() + " " + option + " -af 0 -kn -i '" +
                              original_file.string() + "' -o '" + out.string() + "' > '" +
                              out.string() + ".log' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Character original = load_gltf(original_file);
  const Character variant = load_gltf(out);
  const double time = 0.6 * original.animations.at(0).end_time();
  const test::VariantFigures f = test::expect_variant_poses_as_original(original, variant, 0, time);
  std::printf(
      "CesiumMan %s: rest %.3g (step %.3g), weights %.3g (step %.3g), posed %.3g "
      "(tolerance up to %.3g, worst ratio %.3g), normals %.3g rad (tolerance %.3g)\n",
      option.c_str(), f.position_error, f.position_step, f.weight_error, f.weight_step,
      f.posed_error, f.posed_tolerance, f.posed_ratio, f.normal_error, f.normal_tolerance);
  std::printf("CesiumMan %s: stats means within %.3g degrees\n", option.c_str(),
              test::expect_stats_agree(original, variant, 0, time));
}

INSTANTIATE_TEST_SUITE_P(Gltfpack, MeshoptShared, ::testing::Values("-cc", "-cf"),
                         [](const auto& info) { return info.param.substr(1); });

}  // namespace
}  // namespace skinray
