// The comparison layout: size, panel count and placement, captions drawn, the colour bar.
#include <gtest/gtest.h>

#include <algorithm>

#include "renderer/figures/compare_layout.h"
#include "renderer/figures/compare_still.h"
#include "renderer/tracing/embree_device.h"
#include "test_meshes.h"

namespace skinray {
namespace {

float brightest(const Image& image, int x0, int y0, int x1, int y1) {
  float best = 0.0f;
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x)
      best = std::max(best, image.at(x, y).x + image.at(x, y).y + image.at(x, y).z);
  return best / 3.0f;
}

TEST(CompareLayout, PanelsInARowWithCaptionsAndColorBar) {
  std::vector<Image> images;
  for (int i = 0; i < 5; ++i) images.emplace_back(80, 60, glm::vec3(0.1f * i, 0.2f, 0.3f));
  std::vector<LayoutPanel> panels;
  for (int i = 0; i < 5; ++i) panels.push_back({&images[i], "panel " + std::to_string(i)});
  const Colormap colormap;
  const CompareLayout layout = compose_layout(panels, "title", ColorBarSpec{}, colormap);

  ASSERT_EQ(layout.panels.size(), 5u);
  EXPECT_GE(layout.image.width, 5 * 80);
  EXPECT_LE(layout.image.width, 5 * 80 + 6 * 20);
  EXPECT_GT(layout.image.height, 60);
  for (int i = 0; i < 5; ++i) {
    const PanelRect& r = layout.panels[i];
    EXPECT_EQ(r.width, 80);
    EXPECT_EQ(r.height, 60);
    EXPECT_GE(r.x, 0);
    EXPECT_LE(r.x + r.width, layout.image.width);
    EXPECT_LE(r.y + r.height, layout.image.height);
    if (i > 0) {
      EXPECT_GE(r.x, layout.panels[i - 1].x + 80);  // left to right, no overlap
    }
    EXPECT_EQ(r.y, layout.panels[0].y);  // one row
    // The panel is pasted unchanged (corners included).
    for (glm::ivec2 p : {glm::ivec2(0, 0), glm::ivec2(79, 59), glm::ivec2(40, 30)})
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(layout.image.at(r.x + p.x, r.y + p.y)[k], images[i].at(p.x, p.y)[k], 1e-6f);
    // A caption is drawn below it (white text on the dark canvas).
    EXPECT_GT(brightest(layout.image, r.x, r.y + r.height, r.x + r.width, r.y + r.height + 30),
              0.5f);
  }
  // The title above the panels.
  EXPECT_GT(brightest(layout.image, 0, 0, layout.image.width, layout.panels[0].y), 0.5f);
  // The colour bar runs from the map's bottom to its top.
  const PanelRect& bar = layout.color_bar;
  ASSERT_GT(bar.width, 0);
  const glm::vec3 left = layout.image.at(bar.x, bar.y + bar.height / 2);
  const glm::vec3 right = layout.image.at(bar.x + bar.width - 1, bar.y + bar.height / 2);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(left[k], colormap(0.0f)[k], 1e-5f);
    EXPECT_NEAR(right[k], colormap(1.0f)[k], 1e-5f);
  }
  // Without a bar the layout is shorter.
  const CompareLayout plain = compose_layout(panels, "title", std::nullopt, colormap);
  EXPECT_LT(plain.image.height, layout.image.height);
  EXPECT_EQ(plain.color_bar.width, 0);
  // Mismatched panel sizes are refused.
  Image odd(81, 60);
  panels[2].image = &odd;
  EXPECT_THROW(compose_layout(panels, "t", std::nullopt, colormap), std::invalid_argument);
}

TEST(CompareLayout, RowsUnderHeadingsWithMarkedPanels) {
  const Image grey(80, 60, glm::vec3(0.2f)), blue(80, 60, glm::vec3(0.1f, 0.1f, 0.6f));
  const PanelRect mark{10, 5, 30, 20};
  std::vector<LayoutRow> rows(2);
  for (int i = 0; i < 3; ++i) {
    rows[0].panels.push_back({&grey, "full " + std::to_string(i), mark});
    rows[1].panels.push_back({&blue, "close " + std::to_string(i)});
  }
  rows[1].heading = "close-up: elbow";
  const CompareLayout two = compose_layout(std::span<const LayoutRow>(rows), "t", {});
  const CompareLayout one = compose_layout(rows[0].panels, "t", std::nullopt);
  ASSERT_EQ(two.panels.size(), 6u);
  EXPECT_EQ(two.image.width, one.image.width);
  for (int i = 0; i < 3; ++i) {
    const PanelRect& top = two.panels[i];
    const PanelRect& bottom = two.panels[3 + i];
    EXPECT_EQ(bottom.x, top.x);
    // Under the first row's captions and the heading, which is drawn between them.
    EXPECT_GT(bottom.y, top.y + 60 + 20);
    EXPECT_GT(brightest(two.image, 0, top.y + 60 + 20, two.image.width, bottom.y), 0.5f);
    EXPECT_EQ(two.image.at(bottom.x + 12, bottom.y + 8), blue.at(0, 0)) << "close-ups unmarked";
    // The mark's outline, one pixel wide at this size; inside and outside it the panel as is.
    const glm::vec3 edge = two.image.at(top.x + mark.x, top.y + mark.y + 10);
    EXPECT_GT(edge.x, 0.9f);
    EXPECT_LT(edge.z, 0.1f);
    EXPECT_EQ(two.image.at(top.x + mark.x + mark.width - 1, top.y + mark.y + 10), edge);
    EXPECT_EQ(two.image.at(top.x + mark.x + 10, top.y + mark.y + mark.height - 1), edge);
    EXPECT_EQ(two.image.at(top.x + mark.x + 1, top.y + mark.y + 10), grey.at(0, 0));
    EXPECT_EQ(two.image.at(top.x + mark.x - 1, top.y + mark.y + 10), grey.at(0, 0));
  }
  // A close-up of another size, or an empty row, is refused.
  const Image small(40, 30);
  rows[1].panels[1].image = &small;
  EXPECT_THROW(compose_layout(std::span<const LayoutRow>(rows), "t", {}), std::invalid_argument);
  rows[1].panels.clear();
  EXPECT_THROW(compose_layout(std::span<const LayoutRow>(rows), "t", {}), std::invalid_argument);
}

TEST(CompareStill, PaperOrderFivePanelsOrMoreWithMethods) {
  test::TestScene scene;
  const test::MeshData sphere = test::make_sphere(glm::vec3(0.0f), 1.0f, 48, 24);
  const int part = test::add_mesh(scene, sphere, glm::vec4(0.8f));
  // Each method tilted its own way: no two agree (methods that agree would share a panel).
  const auto tilted = [&](glm::vec3 by) {
    std::vector<glm::vec3> normals;
    for (const glm::vec3& n : sphere.normals) normals.push_back(glm::normalize(n + by));
    return normals;
  };
  scene.set_normals(part, NormalMethod::kEq2, tilted({0.0f, 0.02f, 0.0f}));  // a little
  scene.set_normals(part, NormalMethod::kEq3, tilted({0.3f, 0.0f, 0.0f}));
  scene.set_normals(part, NormalMethod::kBlended, tilted({0.0f, 0.0f, 0.3f}));
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);
  RenderSettings settings;
  settings.width = 64, settings.height = 48, settings.spp = 2;
  const FrameView view = make_frame_view(scene.posed, settings);

  const std::vector<NormalMethod> paper = default_compared_methods();
  const CompareStill still = render_compare_still(rays, scene.posed, view, paper, "t", settings);
  ASSERT_EQ(still.layout.panels.size(), 5u);
  ASSERT_EQ(still.errors.size(), 2u);
  EXPECT_EQ(still.errors[0].method, NormalMethod::kEq2);
  EXPECT_EQ(still.errors[1].method, NormalMethod::kEq3);
  EXPECT_LT(still.errors[0].max_deg, 2.0);
  EXPECT_GT(still.errors[0].max_deg, 0.1);
  EXPECT_GT(still.errors[1].max_deg, 5.0);
  // Panel (a) is the exact render, (e) the eq3 error view, from the same hits.
  const FrameHits hits = trace_frame(rays, view, settings);
  const Image exact = shade_method(hits, rays, scene.posed, view, NormalMethod::kExact, settings);
  const ErrorView error = shade_error(hits, rays, scene.posed, NormalMethod::kEq3, settings);
  const PanelRect& a = still.layout.panels[0];
  const PanelRect& e = still.layout.panels[4];
  for (int y = 0; y < 48; y += 7)
    for (int x = 0; x < 64; x += 7)
      for (int k = 0; k < 3; ++k) {
        EXPECT_FLOAT_EQ(still.layout.image.at(a.x + x, a.y + y)[k], exact.at(x, y)[k]);
        EXPECT_FLOAT_EQ(still.layout.image.at(e.x + x, e.y + y)[k], error.image.at(x, y)[k]);
      }

  const std::vector<NormalMethod> more = {NormalMethod::kEq2, NormalMethod::kEq3,
                                          NormalMethod::kBlended, NormalMethod::kExact};
  const CompareStill seven = render_compare_still(rays, scene.posed, view, more, "t", settings);
  EXPECT_EQ(seven.layout.panels.size(), 7u);  // exact listed again is not a second panel
  EXPECT_EQ(seven.errors.size(), 3u);
  EXPECT_GT(seven.layout.image.width, still.layout.image.width + 2 * 64);
}

TEST(Camera, FramingFitsTheBoxTightly) {
  const glm::vec3 lo(-1.0f, 0.0f, -0.5f), hi(1.0f, 3.0f, 0.5f);
  for (float azimuth : {0.0f, 30.0f, 90.0f, 200.0f})
    for (float aspect : {0.5f, 4.0f / 3.0f, 3.0f}) {
      CameraFraming framing;
      framing.azimuth_deg = azimuth;
      const Camera camera = frame_camera(lo, hi, aspect, framing);
      float extreme = 0.0f;  // largest |screen coordinate| over the corners, -1..1 is the image
      for (int c = 0; c < 8; ++c) {
        const glm::vec3 p(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z);
        const glm::vec2 q = test::project(camera, p, 2, 2) - glm::vec2(1.0f);
        extreme = std::max({extreme, std::abs(q.x), std::abs(q.y)});
      }
      EXPECT_LE(extreme, 1.0f / framing.margin + 1e-4f) << azimuth << " " << aspect;
      EXPECT_GE(extreme, 1.0f / framing.margin - 1e-3f) << azimuth << " " << aspect;
    }
  // Azimuth 0 looks along -Z from +Z; the camera is above the centre for positive elevation.
  const Camera front = frame_camera(lo, hi, 1.0f, CameraFraming{0.0f, 15.0f, 30.0f, 1.1f});
  EXPECT_NEAR(front.forward.x, 0.0f, 1e-6f);
  EXPECT_LT(front.forward.z, 0.0f);
  EXPECT_GT(front.position.y, 1.5f);
  EXPECT_NEAR(glm::dot(front.right, front.up), 0.0f, 1e-6f);
}

}  // namespace
}  // namespace skinray
