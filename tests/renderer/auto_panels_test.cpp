// Automatic choices of the stills: the error scale (1-2-5 steps over the 99th percentile), the
// panel shape (the figure's projected bounds), and the signed luminance difference panels
// (against the Phong formula on a sphere whose normals are turned by a known angle).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "renderer/figures/panel_size.h"
#include "renderer/images/colormap.h"
#include "renderer/tracing/auto_scale.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "test_meshes.h"

namespace skinray {
namespace {

TEST(AutoScale, RoundsUpToTheNext125Step) {
  EXPECT_DOUBLE_EQ(round_up_125(0.3), 0.5);
  EXPECT_DOUBLE_EQ(round_up_125(5.0), 5.0);
  EXPECT_DOUBLE_EQ(round_up_125(7.3), 10.0);
  EXPECT_DOUBLE_EQ(round_up_125(12.0), 20.0);
  EXPECT_DOUBLE_EQ(round_up_125(51.0), 100.0);
  EXPECT_DOUBLE_EQ(round_up_125(1.0), 1.0);
  EXPECT_DOUBLE_EQ(round_up_125(1.01), 2.0);
  EXPECT_DOUBLE_EQ(round_up_125(0.042), 0.05);
  EXPECT_DOUBLE_EQ(round_up_125(0.0), 0.0);
}

// 1000 hit pixels: 980 at 1 degree, 10 at `p99`, 10 at 170 degrees, and 500 misses (NaN):
// the 990th smallest hit value (nearest rank) is `p99`; the maximum and the mean are not.
std::vector<float> error_field(float p99) {
  std::vector<float> field;
  for (int k = 999; k >= 0; --k) {  // largest first: nothing may assume sorted input
    field.push_back(k < 980 ? 1.0f : k < 990 ? p99 : 170.0f);
    if (k % 2 == 0) field.push_back(std::numeric_limits<float>::quiet_NaN());
  }
  return field;
}

TEST(AutoScale, ErrorScaleIsThe99thPercentileRoundedUpAndAtLeastOneDegree) {
  // The field's construction: 1000 hits, 500 misses.
  const std::vector<float> probe = error_field(7.3f);
  int hits = 0;
  for (float v : probe) hits += !std::isnan(v);
  ASSERT_EQ(hits, 1000);
  EXPECT_FLOAT_EQ(float(finite_quantile(probe, 0.99)), 7.3f);
  EXPECT_DOUBLE_EQ(auto_error_max_deg(error_field(7.3f)), 10.0);
  EXPECT_DOUBLE_EQ(auto_error_max_deg(error_field(0.3f)), 1.0);  // never below 1 degree
  EXPECT_DOUBLE_EQ(auto_error_max_deg(error_field(5.0f)), 5.0);
  EXPECT_DOUBLE_EQ(auto_error_max_deg(error_field(12.0f)), 20.0);
  EXPECT_DOUBLE_EQ(auto_error_max_deg(error_field(51.0f)), 100.0);
  EXPECT_DOUBLE_EQ(auto_error_max_deg({}), 1.0);  // nothing hit
  // The difference scale: |values|, no degree floor.
  EXPECT_DOUBLE_EQ(auto_diff_max(std::vector<float>(100, -0.07f)), 0.1);
  EXPECT_DOUBLE_EQ(auto_diff_max(std::vector<float>(100, 0.0f)), kMinDiffMax);
}

TEST(PanelSize, FollowsTheProjectedBoundsAtAbout640x480Pixels) {
  CameraFraming front;
  front.azimuth_deg = 0.0f, front.elevation_deg = 0.0f;
  // Seen from the front a 2 x 3 (x, y) box is 2:3: sqrt(307200 * 3 / 2) = 678.8 high.
  const Bounds standing{glm::vec3(-1.0f, 0.0f, 0.0f), glm::vec3(1.0f, 3.0f, 0.0f)};
  const PanelSize portrait = auto_panel_size(standing, front);
  EXPECT_EQ(portrait.width, 452);
  EXPECT_EQ(portrait.height, 678);
  // Lying, it is 3:2.
  const Bounds lying{glm::vec3(0.0f), glm::vec3(3.0f, 2.0f, 0.0f)};
  const PanelSize landscape = auto_panel_size(lying, front);
  EXPECT_EQ(landscape.width, 678);
  EXPECT_EQ(landscape.height, 452);
  // At the default framing (azimuth 30, elevation 15) a tall box is still portrait, a wide one
  // landscape, and the pixel count stays near 640 x 480.
  const Bounds tall{glm::vec3(-0.3f, 0.0f, -0.2f), glm::vec3(0.3f, 1.8f, 0.2f)};
  const Bounds wide{glm::vec3(-1.0f, 0.0f, -0.5f), glm::vec3(1.0f, 0.6f, 0.5f)};
  for (const Bounds& box : {tall, wide}) {
    const PanelSize size = auto_panel_size(box, CameraFraming{});
    EXPECT_EQ(size.width % 2, 0);
    EXPECT_EQ(size.height % 2, 0);
    EXPECT_NEAR(double(size.width) * size.height, kAutoPanelPixels, 0.01 * kAutoPanelPixels);
  }
  EXPECT_LT(auto_panel_size(tall, CameraFraming{}).width,
            auto_panel_size(tall, CameraFraming{}).height);
  EXPECT_GT(auto_panel_size(wide, CameraFraming{}).width,
            auto_panel_size(wide, CameraFraming{}).height);
  // A very thin figure is clamped to 9:16.
  const Bounds pole{glm::vec3(0.0f), glm::vec3(0.01f, 5.0f, 0.0f)};
  EXPECT_NEAR(projected_aspect(pole, front), 9.0 / 16.0, 1e-9);
  // Over several azimuths the widest view counts: 2 x 3 x 4 is 2:3 from the front, 4:3 from
  // the side.
  const Bounds block{glm::vec3(0.0f), glm::vec3(2.0f, 3.0f, 4.0f)};
  const float azimuths[] = {0.0f, 90.0f};
  EXPECT_NEAR(projected_aspect(block, front), 2.0 / 3.0, 1e-5);
  EXPECT_NEAR(projected_aspect(block, front, azimuths), 4.0 / 3.0, 1e-5);
}

Camera looking_at(glm::vec3 position, glm::vec3 target, float fov) {
  Camera camera;
  camera.position = position;
  camera.forward = glm::normalize(target - position);
  camera.right = glm::normalize(glm::cross(camera.forward, glm::vec3(0, 1, 0)));
  camera.up = glm::cross(camera.right, camera.forward);
  camera.vertical_fov_deg = fov;
  camera.aspect = 1.0f;
  return camera;
}

glm::dvec3 rotate_about_y(glm::dvec3 n, double degrees) {
  const double a = glm::radians(degrees), c = std::cos(a), s = std::sin(a);
  return {c * n.x + s * n.z, n.y, -s * n.x + c * n.z};
}

// The Phong formula (skinning/README.md) in double, for one directional light that reaches the
// surface when `lit` (the light is in front of the geometric surface).
double phong_luminance(glm::dvec3 color, glm::dvec3 n, glm::dvec3 v, glm::dvec3 l, bool lit,
                       const ShadingSettings& s) {
  glm::dvec3 result = double(s.ambient) * color;
  const double n_dot_l = glm::dot(n, l);
  if (lit && n_dot_l > 0.0) {
    const glm::dvec3 r = 2.0 * n_dot_l * n - l;
    const double spec = std::pow(std::max(0.0, glm::dot(r, v)), double(s.shininess));
    result += double(s.diffuse) * n_dot_l * color + double(s.specular) * spec;
  }
  return 0.2126 * result.x + 0.7152 * result.y + 0.0722 * result.z;
}

TEST(DiffPanel, SignedLuminanceDifferenceIsThePhongDifferenceAndChangesSignAcrossTheHighlight) {
  constexpr double kTurnDeg = 4.0;
  test::TestScene scene;
  const glm::vec4 color(0.8f, 0.6f, 0.5f, 1.0f);
  const test::MeshData sphere = test::make_sphere(glm::vec3(0.0f), 1.0f, 512, 256);
  const int part = test::add_mesh(scene, sphere, color);
  std::vector<glm::vec3> turned;
  for (const glm::vec3& n : sphere.normals)
    turned.push_back(glm::vec3(rotate_about_y(glm::dvec3(n), kTurnDeg)));
  scene.set_normals(part, NormalMethod::kEq2, turned);
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);

  RenderSettings settings;
  // The difference of Phong's values: the displayed colours are those through the tone curve,
  // which tone_curve_test checks.
  settings.shading.tone = ToneCurveKind::kNone;
  settings.width = settings.height = 96;
  settings.spp = 1;  // the pixel centre
  settings.shading.shadows = false;
  FrameView view;
  view.camera = looking_at({0, 0, 4}, {0, 0, 0}, 35.0f);
  Light light;
  light.direction = glm::normalize(glm::vec3(-0.5f, -0.3f, -1.0f));  // from the upper right
  light.color = glm::vec3(1.0f);
  view.lights = {light};

  // With the shaded panels (their pixels reused) and alone (shaded for the difference).
  const std::vector<PanelSpec> with_shaded = {
      {PanelSpec::Kind::kShaded, NormalMethod::kExact},
      {PanelSpec::Kind::kShaded, NormalMethod::kEq2},
      {PanelSpec::Kind::kDiff, NormalMethod::kEq2, NormalMethod::kExact}};
  const RenderedPanels rendered = render_panels(rays, scene.posed, view, settings, with_shaded);
  const std::vector<PanelSpec> alone = {with_shaded[2]};
  const RenderedPanels alone_rendered = render_panels(rays, scene.posed, view, settings, alone);
  const std::vector<float>& diff = rendered.panels[2].pixel_values;
  ASSERT_EQ(diff.size(), std::size_t(96 * 96));
  for (std::size_t i = 0; i < diff.size(); ++i) {  // NaN (background) included
    const float a = alone_rendered.panels[0].pixel_values[i];
    EXPECT_TRUE(a == diff[i] || (std::isnan(a) && std::isnan(diff[i]))) << "pixel " << i;
  }
  EXPECT_EQ(alone_rendered.diff_max, rendered.diff_max);
  EXPECT_DOUBLE_EQ(rendered.diff_max, auto_diff_max(diff));

  // The highlight's centre (where R.V = 1 for the exact normal) and the pixels whose
  // difference is clearly positive or negative.
  const glm::dvec3 l = -glm::dvec3(light.direction);
  int checked = 0;
  double best_spec = 0.0, highlight_x = 0.0;
  double positive_x = 0.0, negative_x = 0.0;
  int positives = 0, negatives = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      const glm::dvec3 o(view.camera.position);
      const glm::dvec3 d(view.camera.ray_direction((x + 0.5f) / 96.0f, (y + 0.5f) / 96.0f));
      const double b = glm::dot(o, d), c = glm::dot(o, o) - 1.0, disc = b * b - c;
      const float got = diff[std::size_t(y) * 96 + x];
      if (disc < -0.05) {
        EXPECT_TRUE(std::isnan(got)) << "background pixel " << x << "," << y;
        continue;
      }
      if (disc <= 0.0) continue;
      const glm::dvec3 n = glm::normalize(o + (-b - std::sqrt(disc)) * d);
      if (glm::dot(n, -d) < 0.2) continue;  // the silhouette, where facets leave the sphere
      // The light's terminator is the geometric surface's: skipped where a facet and the
      // sphere may disagree.
      if (std::abs(glm::dot(n, l)) < 0.02) continue;
      const bool lit = glm::dot(n, l) > 0.0;
      const double expected = phong_luminance(glm::dvec3(color), rotate_about_y(n, kTurnDeg), -d, l,
                                              lit, settings.shading) -
                              phong_luminance(glm::dvec3(color), n, -d, l, lit, settings.shading);
      EXPECT_NEAR(got, expected, 1.0 / 255.0) << "pixel " << x << "," << y;
      ++checked;
      const glm::dvec3 r = 2.0 * glm::dot(n, l) * n - l;
      const double spec = glm::dot(r, -d);
      if (spec > best_spec) best_spec = spec, highlight_x = x;
      if (got > 0.05) positive_x += x, ++positives;
      if (got < -0.05) negative_x += x, ++negatives;
    }
  EXPECT_GT(checked, 3000);
  ASSERT_GT(positives, 5);
  ASSERT_GT(negatives, 5);
  ASSERT_GT(best_spec, 0.999);  // the highlight is in view
  // Turning the normals moves the highlight: brighter on one side, darker on the other.
  positive_x /= positives, negative_x /= negatives;
  EXPECT_LT((positive_x - highlight_x) * (negative_x - highlight_x), 0.0)
      << "brighter at x = " << positive_x << ", darker at x = " << negative_x
      << ", highlight at x = " << highlight_x;

  // The colours: red where brighter, blue where darker, near white where equal.
  const Image& image = rendered.panels[2].image;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      const float d = diff[std::size_t(y) * 96 + x];
      if (std::isnan(d)) continue;
      const glm::vec3 c = image.at(x, y);
      if (d > 0.5 * rendered.diff_max) {
        EXPECT_GT(c.x, c.z) << x << "," << y;
      }
      if (d < -0.5 * rendered.diff_max) {
        EXPECT_GT(c.z, c.x) << x << "," << y;
      }
    }
  const Colormap diverging = Colormap::diverging();
  EXPECT_GT(diverging(0.5f).x, 0.8f);  // the middle is near white
  EXPECT_GT(diverging(0.5f).z, 0.8f);
}

TEST(RenderPanels, AutomaticErrorScaleColoursAsTheFixedScaleItChose) {
  test::TestScene scene;
  const test::MeshData sphere = test::make_sphere(glm::vec3(0.0f), 1.0f, 64, 32);
  const int part = test::add_mesh(scene, sphere, glm::vec4(0.8f));
  std::vector<glm::vec3> tilted, twisted;
  for (const glm::vec3& n : sphere.normals) {
    tilted.push_back(glm::vec3(rotate_about_y(glm::dvec3(n), 6.0 * n.y * n.y)));
    twisted.push_back(glm::vec3(rotate_about_y(glm::dvec3(n), 30.0 * n.x * n.x)));
  }
  scene.set_normals(part, NormalMethod::kEq2, tilted);
  scene.set_normals(part, NormalMethod::kEq3, twisted);
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);
  RenderSettings settings;
  settings.width = 72, settings.height = 56;
  settings.spp = 4;
  FrameView view;
  view.camera = looking_at({0, 0, 4}, {0, 0, 0}, 35.0f);
  view.camera.aspect = 72.0f / 56.0f;
  const std::vector<PanelSpec> specs = {
      {PanelSpec::Kind::kShaded, NormalMethod::kExact},
      {PanelSpec::Kind::kError, NormalMethod::kEq2, NormalMethod::kExact},
      {PanelSpec::Kind::kError, NormalMethod::kEq3, NormalMethod::kExact}};
  RenderSettings automatic = settings;
  automatic.auto_error_max = true;
  const RenderedPanels chosen = render_panels(rays, scene.posed, view, automatic, specs);
  // One scale for both error panels, from both panels' pixels.
  std::vector<float> all = chosen.panels[1].pixel_values;
  all.insert(all.end(), chosen.panels[2].pixel_values.begin(), chosen.panels[2].pixel_values.end());
  EXPECT_DOUBLE_EQ(chosen.error_max_deg, auto_error_max_deg(all));
  EXPECT_GT(chosen.error_max_deg, 1.0);
  EXPECT_LT(chosen.error_max_deg, 60.0);
  // The same images, to the bit, as that scale given as a number.
  RenderSettings fixed = settings;
  fixed.error_max_deg = float(chosen.error_max_deg);
  const RenderedPanels given = render_panels(rays, scene.posed, view, fixed, specs);
  EXPECT_EQ(given.error_max_deg, chosen.error_max_deg);
  for (std::size_t k = 0; k < specs.size(); ++k) {
    EXPECT_EQ(given.panels[k].image.pixels, chosen.panels[k].image.pixels) << "panel " << k;
    EXPECT_EQ(given.panels[k].max_deg, chosen.panels[k].max_deg);
  }
  // And not the default scale's.
  const RenderedPanels default_scale = render_panels(rays, scene.posed, view, settings, specs);
  EXPECT_NE(default_scale.panels[1].image.pixels, chosen.panels[1].image.pixels);
}

}  // namespace
}  // namespace skinray
