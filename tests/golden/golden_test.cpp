// Image-diff regression tests: small renders of every built-in character (and of the shared
// characters where ../shared/models exists) against committed golden PNGs. Rendered in-process
// through the renderer's API. Regenerate on purpose: see tests/golden/README.md.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include "renderer/check_run.h"
#include "renderer/check_spec.h"
#include "renderer/figures/compare_still.h"
#include "renderer/images/image_output.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "scenes/builtin_characters.h"
#include "skinning/base/input_error.h"
#include "skinning/posing.h"
#include "tests/golden/checker_quad_model.h"
#include "tests/golden/golden_compare.h"
#include "tests/golden/normal_mapped_model.h"

namespace skinray::golden {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenDir = fs::path(SKINRAY_SOURCE_DIR) / "tests" / "golden";
const fs::path kOutputDir = fs::path(SKINRAY_BINARY_DIR) / "tests" / "golden" / "output";

// 160x120, 4 samples (as in builtin.json's defaults): fast, and antialiased so that a flipped
// silhouette sample moves a pixel by a quarter of the edge contrast at most.
RenderSettings golden_settings() {
  RenderSettings settings;
  settings.width = 160;
  settings.height = 120;
  settings.spp = 4;
  return settings;
}

// A built-in character posed at its showcase time with every method's normals, its scene and
// its view: for the tests that change one thing of a golden render.
struct PosedScene {
  Character character;
  std::unique_ptr<PreparedCharacter> prepared;
  PosedCharacter posed;
  std::unique_ptr<RayScene> scene;
  FrameView view;
};

const EmbreeDevice& device() {
  static const EmbreeDevice embree;
  return embree;
}

std::unique_ptr<PosedScene> pose_builtin(const std::string& name, const RenderSettings& settings) {
  auto s = std::make_unique<PosedScene>();
  s->character = make_builtin_character(name);
  const int animation = s->character.animations.empty() ? -1 : 0;
  s->prepared = std::make_unique<PreparedCharacter>(prepare_character(s->character));
  const FramePose pose =
      sample_frame_pose(s->character, animation, s->character.showcase_time.value_or(0.0));
  s->posed = pose_character(*s->prepared, pose, kLinearBlendMethods);
  s->scene = std::make_unique<RayScene>(device(), *s->prepared, s->posed);
  s->view = make_frame_view(s->posed, settings);
  return s;
}

// The cases of `spec_file` (tests/golden/*.json, which `skinray check` runs too) whose names
// start with `prefix`_, run as `skinray check` runs them (renderer/check_run.h): rendered,
// compared with the goldens, or rewritten where they differ when updating_goldens().
void expect_matches_goldens(const CheckSpec& spec, const std::string& prefix,
                            std::size_t min_cases = 10) {
  CheckSpec mine{.file = spec.file, .cases = {}};
  for (const CheckCase& c : spec.cases)
    if (c.name.rfind(prefix + "_", 0) == 0) mine.cases.push_back(c);
  // Every method, every error view and the compare still; some characters also have the still
  // with close-ups (focus) and with difference panels (diff).
  ASSERT_GE(mine.cases.size(), min_cases) << spec.file << ": the cases of " << prefix;
  // Each case is reported as soon as it is known (check prints and flushes it then).
  std::vector<std::string> reported;
  const std::vector<CaseResult> results =
      run_check(mine, {.update = updating_goldens(),
                       .out = kOutputDir / prefix,
                       .on_case = [&](const CaseResult& r) { reported.push_back(r.name); }});
  std::vector<std::string> names;
  for (const CaseResult& r : results) names.push_back(r.name);
  std::sort(reported.begin(), reported.end()), std::sort(names.begin(), names.end());
  EXPECT_EQ(reported, names);
  for (const CaseResult& r : results) {
    EXPECT_TRUE(r.passed) << r.name << ": " << r.message
                          << "; if the change is intended, regenerate (tests/golden/README.md)";
    if (r.updated) std::printf("%s\n", r.message.c_str());
  }
}

// --- Built-in characters ----------------------------------------------------------------

class BuiltinGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinGolden, EveryMethodErrorViewAndCompareStillMatch) {
  expect_matches_goldens(read_check_spec(kGoldenDir / "builtin.json"), GetParam());
}

INSTANTIATE_TEST_SUITE_P(Characters, BuiltinGolden,
                         ::testing::Values("arm", "twist", "scale", "bulge"),
                         [](const auto& info) { return info.param; });

// The default still's choices on the figures built for them: the worst time, the front or the
// side that shows the hidden worst joint, the close-up framed for its region; a rigid skin's one
// panel; eq3 = blended sharing a panel.
TEST(WorstViewGolden, TheFiguresDefaultStillsMatch) {
  expect_matches_goldens(read_check_spec(kGoldenDir / "builtin.json"), "figure", 4);
}

// --- Shared characters (skipped when ../shared/models is absent) ------------------------

class SharedGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedGolden, EveryMethodErrorViewAndCompareStillMatch) {
  const fs::path models(SKINRAY_SHARED_MODELS);
  if (!fs::is_directory(models))
    GTEST_SKIP() << "shared models folder " << models << " not found (SKINRAY_SHARED_MODELS): "
                 << "shared-model goldens skipped";
  if (!fs::is_directory(kGoldenDir / "shared") && !updating_goldens())
    GTEST_SKIP() << kGoldenDir / "shared"
                 << " absent: shared-model goldens skipped";
  std::optional<CheckSpec> spec;
  try {
    spec = read_check_spec(kGoldenDir / "shared.json", models);
  } catch (const InputError& e) {  // a model of the SPEC is not in the folder
    GTEST_SKIP() << e.what() << ": shared-model goldens skipped";
  }
  expect_matches_goldens(*spec, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Models, SharedGolden,
                         ::testing::Values("RiggedSimple", "RiggedFigure", "CesiumMan", "Fox",
                                           "SimpleSkin", "RecursiveSkeletons", "RobotExpressive"),
                         [](const auto& info) { return info.param; });

// --- A normal-mapped shared character (generated from CesiumMan) ---------------------------

// CesiumMan with a generated normal map (normal_mapped_model.h), MikkTSpace tangents by the
// loader: each method's render, the mapped error views, exact by tbn, and the compare still of
// the mapped normals (shared_normal_mapped.json).
TEST(NormalMappedGolden, CesiumManWithAGeneratedNormalMapMatches) {
  const fs::path models(SKINRAY_SHARED_MODELS);
  if (!fs::is_regular_file(models / "CesiumMan.glb"))
    GTEST_SKIP() << models / "CesiumMan.glb"
                 << " not found (SKINRAY_SHARED_MODELS): normal-mapped goldens skipped";
  if (!fs::is_directory(kGoldenDir / "shared") && !updating_goldens())
    GTEST_SKIP() << kGoldenDir / "shared"
                 << " absent: normal-mapped goldens skipped";
  const fs::path folder = kOutputDir / "normal_mapped_model";
  fs::create_directories(folder);
  write_normal_mapped_model(models / "CesiumMan.glb", folder, "CesiumManBumps");
  expect_matches_goldens(read_check_spec(kGoldenDir / "shared_normal_mapped.json", folder),
                         "CesiumManBumps");
}

// --- A compressed shared character ------------------------------------------------------

// CesiumMan through the pinned gltfpack (-cc: EXT_meshopt_compression with every filter and
// KHR_mesh_quantization), made into the build folder at test time (shared_compressed.json):
// decoding, dequantizing and posing as rendered. Skipped, saying so, without the shared models
// or gltfpack (.ci/run installs it into the build folder's npmtools/; or SKINRAY_GLTFPACK).
TEST(CompressedGolden, CesiumManThroughGltfpackMatches) {
  const fs::path models(SKINRAY_SHARED_MODELS);
  if (!fs::is_regular_file(models / "CesiumMan.glb"))
    GTEST_SKIP() << models / "CesiumMan.glb"
                 << " not found (SKINRAY_SHARED_MODELS): the compressed golden is skipped";
  const char* set = std::getenv("SKINRAY_GLTFPACK");
  const fs::path gltfpack =
      set ? fs::path(set) : fs::path(SKINRAY_BINARY_DIR) / "npmtools/node_modules/.bin/gltfpack";
  if (::access(gltfpack.c_str(), X_OK) != 0)
    GTEST_SKIP() << "gltfpack is not at " << gltfpack << ": the compressed golden is skipped";
  const fs::path folder = kOutputDir / "compressed";
  fs::create_directories(folder);
  const std::string command = gltfpack.string() + " -cc -af 0 -kn -i '" +
                              (models / "CesiumMan.glb").string() + "' -o '" +
                              (folder / "CesiumManMeshopt.glb").string() + "' > '" +
                              (folder / "gltfpack.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  expect_matches_goldens(read_check_spec(kGoldenDir / "shared_compressed.json", folder),
                         "CesiumManMeshopt", 2);
}

// --- KHR_texture_transform ----------------------------------------------------------------

// A checker quad plain and with its base colour texture moved by a known offset, rotation and
// scale (checker_quad_model.h; texture_transform.json): the transform as rendered.
TEST(TextureTransformGolden, TheCheckerMovesByItsOffsetRotationAndScale) {
  const fs::path folder = kOutputDir / "checker_quads";
  fs::create_directories(folder);
  write_checker_quads(folder);
  expect_matches_goldens(read_check_spec(kGoldenDir / "texture_transform.json", folder), "checker",
                         2);
}

// --- The comparison can fail ------------------------------------------------------------

// These compare with the goldens as they are; while goldens are being rewritten (possibly not
// yet all) they have nothing fixed to compare with.
#define SKIP_WHILE_UPDATING()                                                 \
  if (updating_goldens())                                                     \
  GTEST_SKIP() << "SKINRAY_UPDATE_GOLDENS=1: goldens are being regenerated; " \
                  "run again without it to check them"

// Renders one method of a built-in with `settings` and compares it (never updating) with the
// golden `golden_name`.
GoldenResult compare_changed(const std::string& character, NormalMethod method,
                             const RenderSettings& settings, const std::string& golden_name,
                             const std::string& output_name) {
  if (updating_goldens()) throw std::runtime_error("compare_changed while updating goldens");
  const std::unique_ptr<PosedScene> s = pose_builtin(character, settings);
  const Image image = render_method(*s->scene, s->posed, s->view, method, settings);
  const fs::path output = kOutputDir / "changed";
  fs::create_directories(output);
  const fs::path render = output / (output_name + ".png");
  write_image(image, render);
  return compare_png(render, kGoldenDir / "builtin" / (golden_name + ".png"),
                     output / (output_name + ".diff.png"));
}

TEST(GoldenCanFail, AnotherLight) {
  SKIP_WHILE_UPDATING();
  RenderSettings settings = golden_settings();
  settings.lights.key = 0.0f;  // key light off
  const GoldenResult result =
      compare_changed("arm", NormalMethod::kExact, settings, "arm_exact", "arm_no_key");
  EXPECT_FALSE(result.passed) << result.message;
  EXPECT_GT(result.failing_pixels, 160 * 120 / 20) << result.message;
  // The failure names the render and the diff, and both are there.
  const fs::path output = kOutputDir / "changed";
  EXPECT_NE(result.message.find((output / "arm_no_key.png").string()), std::string::npos);
  EXPECT_NE(result.message.find((output / "arm_no_key.diff.png").string()), std::string::npos);
  EXPECT_TRUE(fs::exists(output / "arm_no_key.diff.png"));
}

TEST(GoldenCanFail, AnotherMethod) {
  SKIP_WHILE_UPDATING();
  // Where the methods differ most: non-uniform scale (eq2 vs exact), the twisted wrist
  // (blended vs exact). In each the whole character is the same but its shading.
  for (const auto& [character, method] :
       {std::pair<std::string, NormalMethod>{"scale", NormalMethod::kEq2},
        {"scale", NormalMethod::kBlended},
        {"twist", NormalMethod::kBlended},
        {"arm", NormalMethod::kBlended}}) {
    const std::string name = character + "_" + std::string(method_name(method)) + "_as_exact";
    const GoldenResult result =
        compare_changed(character, method, golden_settings(), character + "_exact", name);
    EXPECT_FALSE(result.passed) << name << ": " << result.message;
    // Not a near miss: ten times the 19 pixels the tolerance lets through.
    EXPECT_GT(result.failing_pixels, 190) << name << ": " << result.message;
  }
}

TEST(GoldenCanFail, FaintChange) {
  SKIP_WHILE_UPDATING();
  RenderSettings settings = golden_settings();
  settings.shading.ambient = 0.13f;  // from 0.10
  const GoldenResult result =
      compare_changed("arm", NormalMethod::kExact, settings, "arm_exact", "arm_ambient");
  EXPECT_FALSE(result.passed) << result.message;
  EXPECT_GT(result.failing_pixels, 190) << result.message;
}

TEST(GoldenStable, OneThreadRendersTheSameImage) {
  SKIP_WHILE_UPDATING();
  const RenderSettings one_thread = golden_settings();
  const std::unique_ptr<PosedScene> s = pose_builtin("twist", one_thread);
  // Threads are capped as the skinray command caps them (renderer/parallel.h).
  Image a, b;
  {
    const tbb::global_control cap(tbb::global_control::max_allowed_parallelism, 1);
    a = render_method(*s->scene, s->posed, s->view, NormalMethod::kExact, one_thread);
  }
  {
    const tbb::global_control cap(tbb::global_control::max_allowed_parallelism, 2);
    b = render_method(*s->scene, s->posed, s->view, NormalMethod::kExact, one_thread);
  }
  // Bit for bit in one process; against the committed golden (made on another machine,
  // perhaps with other SIMD) within the stated tolerance.
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_TRUE(std::equal(a.pixels.begin(), a.pixels.end(), b.pixels.begin()));
  const GoldenResult result =
      compare_changed("twist", NormalMethod::kExact, one_thread, "twist_exact", "twist_1thread");
  EXPECT_TRUE(result.passed) << result.message;
}

// --- The tolerance itself, on synthetic images ------------------------------------------

class GoldenTolerance160x120 : public ::testing::Test {
 protected:
  static constexpr int kWidth = 160, kHeight = 120;
  void SetUp() override {
    // One folder per test: CTest runs them as parallel processes.
    folder_ =
        kOutputDir / "tolerance" / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(folder_);
    base_.resize(std::size_t(kWidth) * kHeight * 3);
    for (std::size_t i = 0; i < base_.size(); ++i) base_[i] = uint8_t(40 + (i * 7) % 150);
    write("golden.png", base_);
  }
  void write(const std::string& name, const std::vector<uint8_t>& pixels) {
    auto out = OIIO::ImageOutput::create((folder_ / name).string());
    ASSERT_TRUE(out->open((folder_ / name).string(),
                          OIIO::ImageSpec(kWidth, kHeight, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
    out->close();
  }
  // `pixels_changed` pixels (spread out) get `delta` codes in their red channel, or every
  // channel of every pixel when pixels_changed < 0.
  GoldenResult compare_changed_by(int pixels_changed, int delta) {
    std::vector<uint8_t> changed = base_;
    if (pixels_changed < 0)
      for (uint8_t& v : changed) v = uint8_t(v + delta);
    else
      for (int p = 0; p < pixels_changed; ++p)
        changed[std::size_t(p) * 613 % (kWidth * kHeight) * 3] += delta;
    write("render.png", changed);
    return compare_png(folder_ / "render.png", folder_ / "golden.png", folder_ / "diff.png");
  }
  fs::path folder_;
  std::vector<uint8_t> base_;
};

TEST_F(GoldenTolerance160x120, IdenticalPasses) {
  const GoldenResult r = compare_changed_by(0, 0);
  EXPECT_TRUE(r.passed) << r.message;
  EXPECT_EQ(r.failing_pixels, 0);
  EXPECT_EQ(r.max_error, 0.0);
}

TEST_F(GoldenTolerance160x120, ThreeCodesOffIsNotAFailingPixel) {
  const GoldenResult r = compare_changed_by(1, 3);
  EXPECT_TRUE(r.passed) << r.message;
  EXPECT_EQ(r.failing_pixels, 0);
}

TEST_F(GoldenTolerance160x120, FourCodesIsAFailingPixel) {
  const GoldenResult r = compare_changed_by(1, 4);
  EXPECT_TRUE(r.passed) << r.message;  // one pixel of 19200 is within the 0.1% allowance
  EXPECT_EQ(r.failing_pixels, 1);
}

TEST_F(GoldenTolerance160x120, UpToOneTenthPercentOfPixelsMayFlip) {
  // 19200 pixels: 19 may fail (0.099%), 20 may not (0.104%).
  EXPECT_TRUE(compare_changed_by(19, 60).passed);
  const GoldenResult r = compare_changed_by(20, 60);
  EXPECT_FALSE(r.passed) << r.message;
  EXPECT_EQ(r.failing_pixels, 20);
  EXPECT_NE(r.message.find("diff (x8)"), std::string::npos);
}

TEST_F(GoldenTolerance160x120, AFaintChangeEverywhereFails) {
  // Two codes on every channel: no failing pixel, but the mean moves by 2/255.
  const GoldenResult r = compare_changed_by(-1, 2);
  EXPECT_EQ(r.failing_pixels, 0);
  EXPECT_NEAR(r.mean_error * 255.0, 2.0, 1e-3);
  EXPECT_FALSE(r.passed) << r.message;
  EXPECT_TRUE(compare_changed_by(-1, 1).passed);  // one code: rounding-level, invisible
}

TEST_F(GoldenTolerance160x120, ASizeChangeFails) {
  auto out = OIIO::ImageOutput::create((folder_ / "small.png").string());
  std::vector<uint8_t> pixels(std::size_t(80) * 60 * 3, 100);
  ASSERT_TRUE(out->open((folder_ / "small.png").string(),
                        OIIO::ImageSpec(80, 60, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  out->close();
  const GoldenResult r = compare_png(folder_ / "small.png", folder_ / "golden.png", {});
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.message.find("is 80x60x3"), std::string::npos) << r.message;
}

TEST_F(GoldenTolerance160x120, AMissingGoldenFailsAndSaysHowToCreateIt) {
  const GoldenResult r = compare_png(folder_ / "golden.png", folder_ / "absent.png", {});
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.message.find("SKINRAY_UPDATE_GOLDENS=1"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace skinray::golden
