// Image-diff regression tests: small renders of every built-in character (and of the shared
// characters where ../shared/models exists) against committed golden PNGs. Rendered in-process
// through the renderer's API. Regenerate on purpose: see tests/golden/README.md.
#include <algorithm>
#include <cmath>
#include <cstdint>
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

#include "renderer/compare_still.h"
#include "renderer/embree_device.h"
#include "renderer/frame_renderer.h"
#include "renderer/image_output.h"
#include "renderer/ray_scene.h"
#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "skinning/posing.h"
#include "tests/golden/golden_compare.h"

namespace skinray::golden {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenDir = fs::path(SKINRAY_SOURCE_DIR) / "tests" / "golden";
const fs::path kOutputDir = fs::path(SKINRAY_BINARY_DIR) / "tests" / "golden" / "output";

// 160x120, 4 samples: fast, and antialiased so that a flipped silhouette sample moves a pixel
// by a quarter of the edge contrast at most.
RenderSettings golden_settings() {
  RenderSettings settings;
  settings.width = 160;
  settings.height = 120;
  settings.spp = 4;
  return settings;
}

// One character at one fixed time.
struct GoldenCase {
  std::string name = {};       // golden file prefix
  std::string builtin = {};    // built-in name, or empty
  std::string model = {};      // file under SKINRAY_SHARED_MODELS, or empty
  std::string animation = {};  // name, or "" for the first
  double time = 0.0;           // seconds; built-ins: their showcase (most bent) time instead
};

std::ostream& operator<<(std::ostream& out, const GoldenCase& c) {
  return out << c.name;
}

// A posed character with every method's normals, its scene and its view.
struct PosedScene {
  Character character;
  std::unique_ptr<PreparedCharacter> prepared;
  PosedCharacter posed;
  std::unique_ptr<RayScene> scene;
  FrameView view;
  std::string title;
};

const EmbreeDevice& device() {
  static const EmbreeDevice embree;
  return embree;
}

std::unique_ptr<PosedScene> pose_case(const GoldenCase& c, const RenderSettings& settings) {
  auto s = std::make_unique<PosedScene>();
  s->character = c.builtin.empty() ? load_gltf(fs::path(SKINRAY_SHARED_MODELS) / c.model)
                                   : make_builtin_character(c.builtin);
  int animation = s->character.animations.empty() ? -1 : 0;
  for (std::size_t i = 0; i < s->character.animations.size(); ++i)
    if (!c.animation.empty() && s->character.animations[i].name == c.animation)
      animation = static_cast<int>(i);
  const double time =
      !c.builtin.empty() && s->character.showcase_time ? *s->character.showcase_time : c.time;
  s->prepared = std::make_unique<PreparedCharacter>(prepare_character(s->character));
  const FramePose pose = sample_frame_pose(s->character, animation, time);
  s->posed = pose_character(*s->prepared, pose, kAllMethods);
  s->scene = std::make_unique<RayScene>(device(), *s->prepared, s->posed);
  s->view = make_frame_view(s->posed, settings);
  const std::string animation_label = animation < 0 ? "(none)"
                                      : s->character.animations[animation].name.empty()
                                          ? "#" + std::to_string(animation)
                                          : s->character.animations[animation].name;
  char title[160];
  std::snprintf(title, sizeof title, "%s, animation %s, t = %.3f s", c.name.c_str(),
                animation_label.c_str(), time);
  s->title = title;
  return s;
}

// Every golden image of a case, named as its file: NAME_METHOD, NAME_error_METHOD,
// NAME_compare.
std::vector<std::pair<std::string, Image>> render_case(const GoldenCase& c,
                                                       const RenderSettings& settings) {
  const std::unique_ptr<PosedScene> s = pose_case(c, settings);
  std::vector<std::pair<std::string, Image>> images;
  const FrameHits hits = trace_frame(*s->scene, s->view, settings);
  for (NormalMethod m : kAllMethods)
    images.emplace_back(c.name + "_" + std::string(method_name(m)),
                        shade_method(hits, *s->scene, s->posed, s->view, m, settings));
  for (NormalMethod m : kAllMethods) {
    if (m == NormalMethod::kExact) continue;
    images.emplace_back(c.name + "_error_" + std::string(method_name(m)),
                        shade_error(hits, *s->scene, s->posed, m, settings).image);
  }
  const std::vector<NormalMethod> compared = default_compared_methods();
  images.emplace_back(c.name + "_compare", render_compare_still(*s->scene, s->posed, s->view,
                                                                compared, s->title, settings)
                                               .layout.image);
  return images;
}

void expect_matches_goldens(const GoldenCase& c, const fs::path& golden_folder) {
  const fs::path output = kOutputDir / c.name;
  for (const auto& [name, image] : render_case(c, golden_settings())) {
    const GoldenResult result = check_golden(image, golden_folder / (name + ".png"), output);
    EXPECT_TRUE(result.passed) << name << ": " << result.message;
    if (result.updated) std::printf("%s\n", result.message.c_str());
  }
}

// --- Built-in characters ----------------------------------------------------------------

class BuiltinGolden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(BuiltinGolden, EveryMethodErrorViewAndCompareStillMatch) {
  expect_matches_goldens(GetParam(), kGoldenDir / "builtin");
}

INSTANTIATE_TEST_SUITE_P(Characters, BuiltinGolden,
                         ::testing::Values(GoldenCase{.name = "arm", .builtin = "arm"},
                                           GoldenCase{.name = "twist", .builtin = "twist"},
                                           GoldenCase{.name = "scale", .builtin = "scale"}),
                         [](const auto& info) { return info.param.name; });

// The comparison still with the luminance difference panels (compare --diff) and the automatic
// error scale, as `skinray compare --scene arm --diff` makes it (at the goldens' size).
TEST(BuiltinGoldenDiff, ArmCompareStillWithDifferencePanelsMatches) {
  RenderSettings settings = golden_settings();
  settings.auto_error_max = true;
  const GoldenCase c{.name = "arm", .builtin = "arm"};
  const std::unique_ptr<PosedScene> s = pose_case(c, settings);
  const CompareStill still = render_compare_still(
      *s->scene, s->posed, s->view, default_compared_methods(), s->title, settings, {.diff = true});
  EXPECT_EQ(still.diffs.size(), 2u);
  EXPECT_GT(still.diff_max, 0.0);
  const GoldenResult result = check_golden(
      still.layout.image, kGoldenDir / "builtin" / "arm_compare_diff.png", kOutputDir / "arm");
  EXPECT_TRUE(result.passed) << result.message;
  if (result.updated) std::printf("%s\n", result.message.c_str());
}

// --- Shared characters (skipped when ../shared/models is absent) ------------------------

class SharedGolden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(SharedGolden, EveryMethodErrorViewAndCompareStillMatch) {
  const GoldenCase& c = GetParam();
  const fs::path model = fs::path(SKINRAY_SHARED_MODELS) / c.model;
  if (!fs::exists(model))
    GTEST_SKIP() << "shared model " << model
                 << " not found (SKINRAY_SHARED_MODELS=" << SKINRAY_SHARED_MODELS
                 << "): shared-model goldens skipped";
  if (!fs::is_directory(kGoldenDir / "shared") && !updating_goldens())
    GTEST_SKIP() << kGoldenDir / "shared"
                 << " absent: shared-model goldens skipped";
  expect_matches_goldens(c, kGoldenDir / "shared");
}

INSTANTIATE_TEST_SUITE_P(
    Models, SharedGolden,
    ::testing::Values(
        GoldenCase{.name = "RiggedSimple", .model = "RiggedSimple.glb", .time = 1.0},
        GoldenCase{.name = "RiggedFigure", .model = "RiggedFigure.glb", .time = 0.6},
        GoldenCase{.name = "CesiumMan", .model = "CesiumMan.glb", .time = 1.0},
        GoldenCase{.name = "Fox", .model = "Fox.glb", .animation = "Walk", .time = 0.35},
        GoldenCase{.name = "SimpleSkin", .model = "SimpleSkin.gltf", .time = 2.0},
        GoldenCase{.name = "RecursiveSkeletons", .model = "RecursiveSkeletons.glb", .time = 1.0},
        GoldenCase{.name = "RobotExpressive",
                   .model = "RobotExpressive.glb",
                   .animation = "Dance",
                   .time = 1.5}),
    [](const auto& info) { return info.param.name; });

// --- The comparison still with close-ups (compare --focus) ------------------------------

// The still with its close-up row of the joint --focus auto picks, as NAME_compare_focus.
void expect_focus_still_matches_golden(const GoldenCase& c, const fs::path& golden_folder) {
  const RenderSettings settings = golden_settings();
  const std::unique_ptr<PosedScene> s = pose_case(c, settings);
  const CompareStill still =
      render_compare_still(*s->scene, s->posed, s->view, default_compared_methods(), s->title,
                           settings, CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}});
  ASSERT_TRUE(still.focus) << c.name << ": no joint visible";
  ASSERT_EQ(still.layout.panels.size(), 10u);
  const std::string name = c.name + "_compare_focus";
  const GoldenResult result =
      check_golden(still.layout.image, golden_folder / (name + ".png"), kOutputDir / c.name);
  EXPECT_TRUE(result.passed) << name << ": " << result.message;
  if (result.updated) std::printf("%s\n", result.message.c_str());
}

TEST(FocusGolden, ArmCompareWithCloseUps) {
  expect_focus_still_matches_golden({.name = "arm", .builtin = "arm"}, kGoldenDir / "builtin");
}

TEST(FocusGolden, CesiumManCompareWithCloseUps) {
  const GoldenCase c{.name = "CesiumMan", .model = "CesiumMan.glb", .time = 1.0};
  const fs::path model = fs::path(SKINRAY_SHARED_MODELS) / c.model;
  if (!fs::exists(model))
    GTEST_SKIP() << "shared model " << model
                 << " not found (SKINRAY_SHARED_MODELS=" << SKINRAY_SHARED_MODELS
                 << "): shared-model goldens skipped";
  if (!fs::is_directory(kGoldenDir / "shared") && !updating_goldens())
    GTEST_SKIP() << kGoldenDir / "shared"
                 << " absent: shared-model goldens skipped";
  expect_focus_still_matches_golden(c, kGoldenDir / "shared");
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
  const GoldenCase c{.name = character, .builtin = character};
  const std::unique_ptr<PosedScene> s = pose_case(c, settings);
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

// --focus none is the still as it was before close-ups existed: the committed one-row golden
// (byte for byte where it was made; within the tolerance on other machines).
TEST(FocusGolden, NoFocusIsTheOneRowStill) {
  SKIP_WHILE_UPDATING();
  const RenderSettings settings = golden_settings();
  const std::unique_ptr<PosedScene> s = pose_case({.name = "arm", .builtin = "arm"}, settings);
  const CompareStill still =
      render_compare_still(*s->scene, s->posed, s->view, default_compared_methods(), s->title,
                           settings, CompareStillOptions{});
  EXPECT_FALSE(still.focus);
  const fs::path output = kOutputDir / "changed";
  fs::create_directories(output);
  write_image(still.layout.image, output / "arm_compare_no_focus.png");
  const GoldenResult result =
      compare_png(output / "arm_compare_no_focus.png", kGoldenDir / "builtin" / "arm_compare.png",
                  output / "arm_compare_no_focus.diff.png");
  EXPECT_TRUE(result.passed) << result.message;
}

TEST(GoldenStable, OneThreadRendersTheSameImage) {
  SKIP_WHILE_UPDATING();
  const RenderSettings one_thread = golden_settings();
  const std::unique_ptr<PosedScene> s =
      pose_case({.name = "twist", .builtin = "twist"}, one_thread);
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
