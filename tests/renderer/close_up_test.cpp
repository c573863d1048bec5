// compare --focus: which vertices the full view sees, the joint and region of the close-up, the
// close-up's camera and lights, and the two-row still. Checked on the built-in arm against a
// literal slow computation over the hits of the whole frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "renderer/figures/close_up_focus.h"
#include "renderer/figures/close_up_view.h"
#include "renderer/figures/compare_still.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/base/input_error.h"
#include "skinning/joint_regions.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

struct ArmScene {
  Character character = make_builtin_character("arm");
  PreparedCharacter prepared = prepare_character(character);
  PosedCharacter posed = pose_character(
      prepared, sample_frame_pose(character, 0, *character.showcase_time), kLinearBlendMethods);
  EmbreeDevice device;
  RayScene scene{device, prepared, posed};
  RenderSettings settings = [] {
    RenderSettings s;
    s.width = 160, s.height = 120, s.spp = 4;
    return s;
  }();
  FrameView view = make_frame_view(posed, settings);
};

using VertexId = std::pair<std::size_t, std::size_t>;  // part, vertex

// Literally: the corners of every triangle a primary ray of the whole frame hit.
std::set<VertexId> corners_of_hit_triangles(const ArmScene& s) {
  const FrameHits hits = trace_frame(s.scene, s.view, s.settings);
  std::set<VertexId> seen;
  for (std::size_t i = 0; i < hits.sample_count(); ++i) {
    if (hits.part[i] < 0) continue;
    const std::size_t p = std::size_t(hits.part[i]);
    const glm::uvec3 c = s.prepared.parts[p].triangles[hits.triangle[i]];
    for (int k = 0; k < 3; ++k) seen.insert({p, c[k]});
  }
  return seen;
}

double eq2_error(const ArmScene& s, VertexId v) {
  const PosedPart& part = s.posed.parts[v.first];
  return angle_degrees(glm::dvec3(part.normals[method_index(NormalMethod::kEq2)][v.second]),
                       glm::dvec3(part.normals[method_index(NormalMethod::kExact)][v.second]));
}

bool contains(const Bounds& box, glm::vec3 p) {
  return glm::all(glm::lessThanEqual(box.lo, p)) && glm::all(glm::lessThanEqual(p, box.hi));
}

TEST(VisibleVertices, AreTheCornersOfTheTrianglesTheFullViewHits) {
  const ArmScene s;
  VisibleVertices visible(s.prepared);
  const PanelSpec spec{PanelSpec::Kind::kShaded, NormalMethod::kExact};
  render_panels(s.scene, s.posed, s.view, s.settings, std::span(&spec, 1),
                [&](const FrameHits& hits) { visible.add(hits); });
  const std::set<VertexId> expected = corners_of_hit_triangles(s);
  ASSERT_GT(expected.size(), 100u);
  EXPECT_LT(expected.size(), s.prepared.parts[0].vertex_count) << "the far side is hidden";
  EXPECT_EQ(visible.count(), expected.size());
  for (std::size_t v = 0; v < s.prepared.parts[0].vertex_count; ++v)
    EXPECT_EQ(visible.visible(0, v), expected.count({0, v}) == 1) << v;
}

TEST(CloseUp, ArmRegionHoldsTheWorstVisibleVertexAndTheEyeStays) {
  const ArmScene s;
  const std::set<VertexId> seen = corners_of_hit_triangles(s);
  VertexId worst = *seen.begin();
  for (const VertexId& v : seen)
    if (eq2_error(s, v) > eq2_error(s, worst)) worst = v;
  ASSERT_GT(eq2_error(s, worst), 1.0) << "the arm's bend makes eq2 err";

  const std::vector<NormalMethod> compared = default_compared_methods();
  const CompareStill still =
      render_compare_still(s.scene, s.posed, s.view, compared, "t", s.settings,
                           CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}});
  ASSERT_TRUE(still.focus);
  ASSERT_TRUE(still.close_up);
  const CloseUpFocus& focus = *still.focus;
  EXPECT_TRUE(contains(focus.region, s.posed.parts[worst.first].positions[worst.second]))
      << "worst visible vertex " << worst.second << " (" << eq2_error(s, worst)
      << " deg) outside the region of " << focus.joint;

  // The joint's visible-vertex statistics, literally.
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(s.prepared);
  std::vector<double> angles;
  for (const VertexId& v : seen)
    if (owners[v.first][v.second] == focus.node) angles.push_back(eq2_error(s, v));
  EXPECT_EQ(focus.visible_vertices, angles.size());
  ASSERT_EQ(focus.methods.size(), 2u);
  EXPECT_EQ(focus.methods[0].method, NormalMethod::kEq2);
  EXPECT_DOUBLE_EQ(focus.methods[0].vs_exact.p95_deg, summarize_angles(angles).p95_deg);
  EXPECT_DOUBLE_EQ(focus.methods[0].vs_exact.max_deg, summarize_angles(angles).max_deg);
  // auto: no other joint's visible vertices have a larger eq2 p95.
  for (int node : focus_joints(s.prepared)) {
    std::vector<double> other;
    for (const VertexId& v : seen)
      if (owners[v.first][v.second] == node) other.push_back(eq2_error(s, v));
    EXPECT_LE(summarize_angles(other).p95_deg, focus.methods[0].vs_exact.p95_deg) << node;
  }

  // Same eye, aimed at the region's centre, narrower.
  const Camera& close = still.close_up->camera;
  EXPECT_EQ(close.position, s.view.camera.position);
  EXPECT_GT(glm::dot(close.forward, glm::normalize(focus.region.center() - close.position)),
            1.0f - 1e-6f);
  EXPECT_LT(close.vertical_fov_deg, s.view.camera.vertical_fov_deg);
  EXPECT_EQ(close.aspect, s.view.camera.aspect);
}

TEST(CloseUp, LightsAreTheFullViewsLights) {
  const ArmScene s;
  const CompareStill still =
      render_compare_still(s.scene, s.posed, s.view, default_compared_methods(), "t", s.settings,
                           CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}});
  ASSERT_TRUE(still.close_up);
  const std::vector<Light>& full = s.view.lights;
  const std::vector<Light>& close = still.close_up->lights;
  ASSERT_EQ(close.size(), full.size());
  ASSERT_EQ(full.size(), 3u);
  for (std::size_t l = 0; l < full.size(); ++l) {
    EXPECT_EQ(close[l].kind, full[l].kind);
    EXPECT_EQ(close[l].position, full[l].position);
    EXPECT_EQ(close[l].direction, full[l].direction);
    EXPECT_EQ(close[l].color, full[l].color);
    EXPECT_EQ(close[l].casts_shadows, full[l].casts_shadows);
  }
  // Lights made for the close-up camera would differ (the fill and rim follow the camera).
  const std::vector<Light> rederived =
      default_lights(still.close_up->camera, s.posed.bounds.lo, s.posed.bounds.hi);
  EXPECT_NE(rederived[1].direction, full[1].direction);
}

TEST(CloseUp, ViewFitsTheRegionTightly) {
  const ArmScene s;
  // A box inside the arm's bounds, off centre.
  const Bounds& arm = s.posed.bounds;
  Bounds region;
  region.extend(arm.lo + glm::vec3(0.3f, 0.2f, 0.4f) * arm.extent());
  region.extend(arm.lo + glm::vec3(0.6f, 0.5f, 0.7f) * arm.extent());
  const float margin = 1.08f;
  const FrameView close = close_up_view(s.view, region, margin);
  float extreme = 0.0f;  // largest |screen coordinate| of a corner, -1..1 is the image
  for (int c = 0; c < 8; ++c) {
    const glm::vec3 p(c & 1 ? region.hi.x : region.lo.x, c & 2 ? region.hi.y : region.lo.y,
                      c & 4 ? region.hi.z : region.lo.z);
    const glm::vec3 q = project_to_pixels(close.camera, p, 2, 2);
    ASSERT_GT(q.z, 0.0f);
    extreme = std::max({extreme, std::abs(q.x - 1.0f), std::abs(q.y - 1.0f)});
  }
  EXPECT_LE(extreme, 1.0f / margin + 1e-4f);
  EXPECT_GE(extreme, 1.0f / margin - 1e-3f);
  // Projected into the full view, the region is a rectangle inside the image, smaller than it.
  const std::optional<PanelRect> rect =
      region_on_image(s.view.camera, region, s.settings.width, s.settings.height);
  ASSERT_TRUE(rect);
  EXPECT_GT(rect->width, 2);
  EXPECT_LT(rect->width, s.settings.width);
  const glm::vec3 centre = project_to_pixels(s.view.camera, region.center(), 160, 120);
  EXPECT_GT(centre.x, rect->x);
  EXPECT_LT(centre.x, rect->x + rect->width);
  EXPECT_GT(centre.y, rect->y);
  EXPECT_LT(centre.y, rect->y + rect->height);
  // The eye inside the box: no narrower view to make, the full one stays.
  Bounds around;
  around.extend(s.view.camera.position - glm::vec3(1.0f));
  around.extend(s.view.camera.position + glm::vec3(0.5f));
  const FrameView inside = close_up_view(s.view, around, margin);
  EXPECT_EQ(inside.camera.forward, s.view.camera.forward);
  EXPECT_EQ(inside.camera.vertical_fov_deg, s.view.camera.vertical_fov_deg);
}

TEST(CloseUp, NamedJointOrUnknownNameListingTheJoints) {
  const ArmScene s;
  EXPECT_EQ(focus_joints(s.prepared), (std::vector<int>{1, 2}));
  EXPECT_EQ(find_focus_joint(s.prepared, "shoulder"), 1);
  EXPECT_EQ(find_focus_joint(s.prepared, "elbow"), 2);
  try {
    find_focus_joint(s.prepared, "knee");
    FAIL() << "knee is no joint of the arm";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'knee'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shoulder, elbow"), std::string::npos) << e.what();
  }
  const CompareStill still =
      render_compare_still(s.scene, s.posed, s.view, default_compared_methods(), "t", s.settings,
                           CompareStillOptions{.focus = {FocusRequest::Kind::kJoint, 1}});
  ASSERT_TRUE(still.focus);
  EXPECT_EQ(still.focus->node, 1);
  EXPECT_EQ(still.focus->joint, "shoulder");
  // Every shoulder vertex the region was made of lies inside it.
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(s.prepared);
  for (const VertexId& v : corners_of_hit_triangles(s)) {
    if (owners[v.first][v.second] == 1) {
      EXPECT_TRUE(contains(still.focus->region, s.posed.parts[v.first].positions[v.second]));
    }
  }
}

TEST(CloseUp, StillHasASecondRowAndMarksTheRegion) {
  const ArmScene s;
  const std::vector<NormalMethod> compared = default_compared_methods();
  const CompareStill one =
      render_compare_still(s.scene, s.posed, s.view, compared, "t", s.settings);
  const CompareStill none = render_compare_still(s.scene, s.posed, s.view, compared, "t",
                                                 s.settings, CompareStillOptions{});
  const CompareStill two =
      render_compare_still(s.scene, s.posed, s.view, compared, "t", s.settings,
                           CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}});
  EXPECT_FALSE(one.focus);
  EXPECT_FALSE(none.focus);
  // No focus is the one-row still, pixel for pixel.
  EXPECT_EQ(none.layout.image.width, one.layout.image.width);
  EXPECT_EQ(none.layout.image.height, one.layout.image.height);
  EXPECT_TRUE(std::equal(none.layout.image.pixels.begin(), none.layout.image.pixels.end(),
                         one.layout.image.pixels.begin()));
  ASSERT_EQ(one.layout.panels.size(), 5u);
  ASSERT_EQ(two.layout.panels.size(), 10u);
  EXPECT_EQ(compare_panel_count(compared, /*diff=*/false, /*close_ups=*/true), 10);
  EXPECT_EQ(two.layout.image.width, one.layout.image.width);
  EXPECT_GT(two.layout.image.height, one.layout.image.height + s.settings.height);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(two.layout.panels[5 + i].x, two.layout.panels[i].x);
    EXPECT_GT(two.layout.panels[5 + i].y, two.layout.panels[i].y + s.settings.height);
  }
  // The close-ups are the panels rendered from the close-up view.
  const Image exact_close =
      render_method(s.scene, s.posed, *two.close_up, NormalMethod::kExact, s.settings);
  const PanelRect& f = two.layout.panels[5];
  for (int y = 0; y < s.settings.height; y += 5)
    for (int x = 0; x < s.settings.width; x += 5)
      EXPECT_EQ(two.layout.image.at(f.x + x, f.y + y), exact_close.at(x, y)) << x << " " << y;
  // The first row's panels are the full view's, but on the region's outline.
  const std::optional<PanelRect> mark =
      region_on_image(s.view.camera, two.focus->region, s.settings.width, s.settings.height);
  ASSERT_TRUE(mark);
  const PanelRect& a = two.layout.panels[0];
  const PanelRect& a1 = one.layout.panels[0];
  int outline = 0, changed_inside = 0;
  for (int y = 0; y < s.settings.height; ++y)
    for (int x = 0; x < s.settings.width; ++x) {
      const bool on_edge = (x == mark->x || x == mark->x + mark->width - 1 || y == mark->y ||
                            y == mark->y + mark->height - 1) &&
                           x >= mark->x && x < mark->x + mark->width && y >= mark->y &&
                           y < mark->y + mark->height;
      const bool same =
          two.layout.image.at(a.x + x, a.y + y) == one.layout.image.at(a1.x + x, a1.y + y);
      (on_edge ? outline : changed_inside) += !same;
    }
  EXPECT_EQ(outline, 2 * (mark->width + mark->height) - 4);
  EXPECT_EQ(changed_inside, 0);
}

}  // namespace
}  // namespace skinray
