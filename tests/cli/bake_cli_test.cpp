// skinray bake end to end: a baked built-in arm (the committed glTF) and CesiumMan (where the
// shared models are) pass the Khronos validator, info and stats recognise the data and stats
// --baked finds it equal to skinray's exact normals to the precision chosen; what cannot be baked
// is refused with exit code 2 and no output.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <tuple>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::run_skinray;

const fs::path kSource = SKINRAY_SOURCE_DIR;
const fs::path kArm = kSource / "tests/data/compressed/arm.gltf";
const fs::path kBulge = kSource / "tests/data/morph/bulge.gltf";
const fs::path kCesiumMan = fs::path(SKINRAY_SHARED_MODELS) / "CesiumMan.glb";
const fs::path kValidatorModules = fs::path(SKINRAY_BINARY_DIR) / "npmtools/node_modules";

double baked_max_deg(const fs::path& file, const std::string& extra = "") {
  const CliRun run = run_skinray("stats " + file.string() + " --baked --json --time 0.8" + extra);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  if (run.exit_code != 0) return 1e9;
  const nlohmann::json doc = nlohmann::json::parse(run.out);
  EXPECT_GT(doc["baked"]["vs_exact"]["count"].get<int>(), 100);
  return doc["baked"]["vs_exact"]["max_deg"].get<double>();
}

TEST(BakeCli, TheBakedArmCarriesExactNormalsToItsPrecision) {
  const fs::path folder = test::fresh_test_folder();
  for (const char* precision : {"float", "snorm16", "snorm8"}) {
    SCOPED_TRACE(precision);
    const fs::path out = folder / (std::string("arm_") + precision + ".glb");
    const CliRun bake =
        run_skinray("bake " + kArm.string() + " -o " + out.string() + " --precision " + precision);
    ASSERT_EQ(bake.exit_code, 0) << bake.all();
    EXPECT_NE(bake.out.find("1 primitive(s), 626 vertices"), std::string::npos) << bake.out;
    const CliRun info = run_skinray("info " + out.string());
    EXPECT_NE(info.out.find("exact-normal data (skinray bake) in 1 primitive(s)"),
              std::string::npos)
        << info.out;
    const double max_deg = baked_max_deg(out);
    std::printf("arm, %s: stats --baked max %.3g degrees\n", precision, max_deg);
    EXPECT_LT(max_deg, std::string(precision) == "float" ? 1e-3 : precision[5] == '1' ? 0.01 : 2.0);
  }
}

// bake --scene writes a built-in as glTF with its data: tests need no model.
TEST(BakeCli, ABuiltinBakesWithoutAFile) {
  const fs::path out = test::fresh_test_folder() / "arm.glb";
  const CliRun bake = run_skinray("bake --scene arm --resolution 16 -o " + out.string());
  ASSERT_EQ(bake.exit_code, 0) << bake.all();
  EXPECT_NE(bake.out.find("626 vertices"), std::string::npos) << bake.out;
  EXPECT_LT(baked_max_deg(out), 1e-3);
  const CliRun morphs = run_skinray("bake --scene bulge -o " + out.string() + "x.glb");
  EXPECT_EQ(morphs.exit_code, 2) << morphs.all();
  EXPECT_NE(morphs.err.find("built-in bulge: skinned mesh(es) with morph targets"),
            std::string::npos)
      << morphs.err;
}

// A relative output path names a file in the command's folder, like any other command's.
TEST(BakeCli, ARelativeOutputIsInTheCurrentFolder) {
  const fs::path folder = test::fresh_test_folder();
  fs::copy_file(kArm, folder / "arm.gltf");
  test::CliOptions in_folder;
  in_folder.working_directory = folder;
  const CliRun run = run_skinray("bake arm.gltf -o arm_baked.gltf", in_folder);
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_TRUE(fs::exists(folder / "arm_baked.gltf"));
}

TEST(BakeCli, CesiumManBakesToItsExactNormals) {
  if (!fs::exists(kCesiumMan)) GTEST_SKIP() << "no shared models at " << SKINRAY_SHARED_MODELS;
  const fs::path out = test::fresh_test_folder() / "CesiumMan_baked.glb";
  const CliRun bake = run_skinray("bake " + kCesiumMan.string() + " -o " + out.string());
  ASSERT_EQ(bake.exit_code, 0) << bake.all();
  EXPECT_LT(baked_max_deg(out), 1e-3);
}

TEST(BakeCli, BakedFilesPassTheKhronosValidator) {
  if (!fs::exists(kValidatorModules / "gltf-validator"))
    GTEST_SKIP() << "npm gltf-validator is not installed in " << kValidatorModules
                 << " (.ci/run installs it)";
  const fs::path folder = test::fresh_test_folder();
  std::string files;
  for (const auto& [in, out, extra] :
       {std::tuple{kArm, folder / "arm.gltf", ""},
        {kArm, folder / "arm.glb", " --precision snorm16"},
        {kBulge, folder / "bulge.glb", " --ignore-morphs --precision snorm8"},
        {kCesiumMan, folder / "CesiumMan.glb", ""},
        {kCesiumMan.parent_path() / "RiggedFigure.glb", folder / "RiggedFigure.glb", ""},
        {kCesiumMan.parent_path() / "RiggedSimple.glb", folder / "RiggedSimple.gltf", ""},
        {fs::path(), folder / "twist.gltf", " --scene twist --resolution 16"}}) {
    if (!in.empty() && !fs::exists(in)) continue;
    const CliRun bake = run_skinray("bake " + in.string() + " -o " + out.string() + extra);
    ASSERT_EQ(bake.exit_code, 0) << bake.all();
    files += " " + out.string();
  }
  const std::string command = "node " + (kSource / "tests/cli/validate_gltf.mjs").string() + " " +
                              kValidatorModules.string() + files + " > " +
                              (folder / "validator.txt").string() + " 2>&1";
  const int status = std::system(command.c_str());
  const std::string report = test::read_file(folder / "validator.txt");
  std::printf("%s", report.c_str());
  EXPECT_EQ(status, 0) << report;
  EXPECT_EQ(report.find('['), std::string::npos) << report;  // no error codes
}

TEST(BakeCli, WhatCannotBeBakedIsRefusedWithNoOutput) {
  const fs::path folder = test::fresh_test_folder();
  const fs::path out = folder / "out.glb";
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"bake " + kBulge.string() + " -o " + out.string(), "skinned mesh(es) with morph targets"},
      {"bake " + kArm.string() + " -o " + out.string() + " --skinning dqs",
       "dual quaternion skinning has no baked form"},
      {"bake " + kArm.string() + " -o " + (folder / "out.obj").string(),
       "the output must be .glb or .gltf"},
      {"bake " + kArm.string() + " -o " + out.string() + " --precision half",
       "one of float, snorm16, snorm8"},
      {"stats " + kArm.string() + " --baked", "no skinned primitive carries baked"},
      {"bake " + kArm.string() + " -o " + (folder / "missing/out.glb").string(), "missing"},
  };
  for (const auto& c : cases) {
    const CliRun run = run_skinray(c.arguments);
    EXPECT_EQ(run.exit_code, 2) << c.arguments << ": " << run.all();
    EXPECT_NE(run.err.find(c.message), std::string::npos) << run.err;
  }
  EXPECT_TRUE(test::files_in(folder).empty());
  // With --ignore-morphs the bulge bakes, and says what its data is.
  const CliRun ignored =
      run_skinray("bake " + kBulge.string() + " -o " + out.string() + " --ignore-morphs");
  ASSERT_EQ(ignored.exit_code, 0) << ignored.all();
  EXPECT_NE(ignored.out.find("morph targets ignored"), std::string::npos) << ignored.out;
}

}  // namespace
}  // namespace skinray
