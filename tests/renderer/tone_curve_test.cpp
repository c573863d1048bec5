// The shaded panels' display curve (renderer/tracing/tone_curve.h): its closed-form properties
// (identity below the knee, continuous with its slope there, increasing, white at the white
// point), the bound it is built on, and the built-in still: no highlight clips to flat white and
// the brightest is still bright.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/images/image_output.h"
#include "renderer/study.h"
#include "renderer/study_options.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/phong.h"
#include "renderer/tracing/tone_curve.h"

namespace skinray {
namespace {

TEST(ToneCurve, IsTheIdentityBelowTheKneeAndReachesWhiteAtTheWhitePoint) {
  const ToneCurve curve = make_tone_curve(ToneCurveKind::kShoulder, 1.0f, 3.2f);
  EXPECT_FLOAT_EQ(curve.white, kToneWhiteMargin * 3.2f);
  for (const float x : {0.0f, 0.1f, 0.3f, 0.5f}) EXPECT_FLOAT_EQ(curve(x), x);
  EXPECT_NEAR(curve(curve.white), 1.0f, 1e-6f);
  EXPECT_LT(curve(3.2f), 1.0f);
  // The exposure scales the radiance first: the knee is met at knee / exposure.
  const ToneCurve bright = make_tone_curve(ToneCurveKind::kShoulder, 2.0f, 3.2f);
  EXPECT_FLOAT_EQ(bright(0.2f), 0.4f);
  EXPECT_NEAR(bright(bright.white / 2.0f), 1.0f, 1e-6f);
  // None: the exposed radiance itself, over 1 included.
  const ToneCurve none = make_tone_curve(ToneCurveKind::kNone, 1.5f, 3.2f);
  EXPECT_FLOAT_EQ(none(2.0f), 3.0f);
}

TEST(ToneCurve, IsIncreasingAndContinuousWithItsSlopeAtTheKnee) {
  const ToneCurve curve = make_tone_curve(ToneCurveKind::kShoulder, 1.0f, 4.0f);
  float previous = -1.0f;
  for (int i = 0; i <= 20000; ++i) {
    const float x = 8.0f * float(i) / 20000.0f;
    const float y = curve(x);
    EXPECT_GT(y, previous) << "at " << x;
    previous = y;
  }
  // One-sided slopes at the knee, by finite differences: 1 on both sides.
  const float h = 1e-3f, k = curve.knee;
  EXPECT_NEAR((curve(k) - curve(k - h)) / h, 1.0f, 1e-3f);
  EXPECT_NEAR((curve(k + h) - curve(k)) / h, 1.0f, 5e-3f);
}

TEST(ToneCurve, WhereNothingCanPassOneTheShoulderIsTheIdentity) {
  // A bound of 0.7 needs no compression: white 1 makes g(t) = t.
  const ToneCurve curve = make_tone_curve(ToneCurveKind::kShoulder, 1.0f, 0.7f);
  EXPECT_FLOAT_EQ(curve.white, 1.0f);
  for (const float x : {0.6f, 0.75f, 0.9f}) EXPECT_NEAR(curve(x), x, 1e-6f);
}

TEST(ToneCurve, TheBoundIsTheLargestChannelOfEveryTermAtItsLargest) {
  Light a, b;
  a.color = glm::vec3(1.0f, 0.5f, 0.25f);
  b.color = glm::vec3(0.25f, 0.5f, 1.0f);
  const std::vector<Light> lights = {a, b};
  // ka C + sum Lc (kd C + ks): red 0.1 + 1.25 (0.7 + 1) = 2.225, blue the same, green 1.8.
  EXPECT_NEAR(brightest_phong_radiance(lights, 0.1f, 1.0f, 0.7f, 1.0f), 2.225f, 1e-6f);
  // No normal, viewer or light direction gives phong() more.
  const PhongSurface surface{glm::vec3(1.0f), 0.7f, glm::vec3(1.0f), 20.0f};
  const glm::vec3 n(0.0f, 0.0f, 1.0f);
  std::vector<Light> head_on = lights;
  for (Light& light : head_on) light.direction = -n;  // both head-on, the viewer too
  const glm::vec3 peak = phong(surface, 0.1f, n, n, glm::vec3(0.0f), head_on, 3u);
  EXPECT_NEAR(std::max({peak.x, peak.y, peak.z}), 2.225f, 1e-5f);
}

// The built-in still's shaded panels, as `compare` makes them by default.
std::vector<Srgb8Pixels> builtin_shaded_panels(ToneCurveKind tone) {
  RenderSettings settings;
  settings.auto_size = true;
  settings.auto_error_max = true;
  settings.shading.tone = tone;
  const Study study({.character = {},
                     .settings = settings,
                     .panels = 5,
                     .error_panels = 2,
                     .focus = "auto",
                     .facing = "auto"});
  std::vector<PanelSpec> specs = {{PanelSpec::Kind::kShaded, NormalMethod::kExact}};
  for (const NormalMethod m : default_compared_methods(SkinningModel::kLinearBlend))
    specs.push_back({PanelSpec::Kind::kShaded, m});
  const RenderedPanels rendered =
      render_panels(*study.pose().scene, study.pose().posed, study.view(), study.settings(), specs);
  EXPECT_EQ(rendered.tone.has_value(), true);
  std::vector<Srgb8Pixels> panels;
  for (const PanelImage& panel : rendered.panels) panels.push_back(encode_srgb8(panel.image));
  return panels;
}

struct Brightness {
  std::size_t flat_white = 0;  // pixels at 255 in all three channels
  int brightest = 0;           // the largest channel value of any pixel
};

Brightness brightness(const std::vector<Srgb8Pixels>& panels) {
  Brightness b;
  for (const Srgb8Pixels& panel : panels)
    for (std::size_t i = 0; i + 2 < panel.size(); i += 3) {
      b.flat_white += panel[i] == 255 && panel[i + 1] == 255 && panel[i + 2] == 255;
      b.brightest = std::max({b.brightest, int(panel[i]), int(panel[i + 1]), int(panel[i + 2])});
    }
  return b;
}

TEST(ToneCurve, NoHighlightOfTheBuiltInStillClipsAndTheBrightestStaysBright) {
  const Brightness shoulder = brightness(builtin_shaded_panels(ToneCurveKind::kShoulder));
  EXPECT_EQ(shoulder.flat_white, 0u);
  EXPECT_GT(shoulder.brightest, 200);
  // Without the curve the same panels clip: the test looks where clipping happens.
  const Brightness none = brightness(builtin_shaded_panels(ToneCurveKind::kNone));
  EXPECT_GT(none.flat_white, 100u);
}

}  // namespace
}  // namespace skinray
