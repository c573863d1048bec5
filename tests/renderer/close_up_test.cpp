// compare --focus: which vertices the full view sees, the joint and region of the close-up, the
// close-up's camera and lights, and the two-row still. Checked on the built-in arm against a
// literal slow computation over the hits of the whole frame.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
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
#include "renderer/tracing/visible_error.h"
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

// The vertices the full view sees, as render_panels' observer collects them.
VisibleVertices seen_by_render(const ArmScene& s) {
  VisibleVertices visible(s.prepared);
  const PanelSpec spec{PanelSpec::Kind::kShaded, NormalMethod::kExact};
  render_panels(s.scene, s.posed, s.view, s.settings, std::span(&spec, 1),
                [&](const FrameHits& hits) { visible.add(hits); });
  return visible;
}

TEST(VisibleVertices, AreTheCornersOfTheTrianglesTheFullViewHits) {
  const ArmScene s;
  const VisibleVertices visible = seen_by_render(s);
  const std::set<VertexId> expected = corners_of_hit_triangles(s);
  ASSERT_GT(expected.size(), 100u);
  EXPECT_LT(expected.size(), s.prepared.parts[0].vertex_count) << "the far side is hidden";
  EXPECT_EQ(visible.count(), expected.size());
  for (std::size_t v = 0; v < s.prepared.parts[0].vertex_count; ++v)
    EXPECT_EQ(visible.visible(0, v), expected.count({0, v}) == 1) << v;
}

// Literally: per joint, over every sample of the whole frame that hits a smooth part, the
// excess of eq2's interpolated normal's angle to exact's over the floor, in pixels; the joint of a
// hit is the dominant joint of its triangle's corner of largest barycentric weight.
std::map<int, double> literal_visible_error(const ArmScene& s) {
  const FrameHits hits = trace_frame(s.scene, s.view, s.settings);
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(s.prepared);
  std::map<int, double> error;
  for (std::size_t i = 0; i < hits.sample_count(); ++i) {
    if (hits.part[i] < 0) continue;
    const std::size_t p = std::size_t(hits.part[i]);
    const glm::uvec3 c = s.prepared.parts[p].triangles[hits.triangle[i]];
    const float w[3] = {1.0f - hits.u[i] - hits.v[i], hits.u[i], hits.v[i]};
    const int nearest = w[0] >= w[1] && w[0] >= w[2] ? 0 : w[1] >= w[2] ? 1 : 2;
    // The angle, from the posed normals themselves: interpolated, in double.
    const auto interpolated = [&](NormalMethod m) {
      const Vec3Soa& n = s.posed.parts[p].normals[method_index(m)];
      glm::dvec3 sum(0.0);
      for (int k = 0; k < 3; ++k) sum += double(w[k]) * glm::dvec3(n[c[k]]);
      return sum;
    };
    const double angle =
        angle_degrees(interpolated(NormalMethod::kEq2), interpolated(NormalMethod::kExact));
    error[owners[p][c[nearest]]] += std::max(0.0, angle - kVisibleErrorFloorDeg) / double(hits.spp);
  }
  return error;
}

TEST(CloseUp, AutoPicksTheJointWithTheMostVisibleErrorAndTheEyeStays) {
  const ArmScene s;
  const std::set<VertexId> seen = corners_of_hit_triangles(s);
  const std::vector<NormalMethod> compared = default_compared_methods();
  const CompareStill still =
      render_compare_still(s.scene, s.posed, s.view, compared, "t", s.settings,
                           CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}});
  ASSERT_TRUE(still.focus);
  ASSERT_TRUE(still.close_up);
  const CloseUpFocus& focus = *still.focus;

  // The candidates are every seen joint's visible error, as the literal sum gives it, largest
  // first; auto takes the first.
  const std::map<int, double> literal = literal_visible_error(s);
  ASSERT_EQ(still.candidates.size(), literal.size());
  for (std::size_t c = 0; c < still.candidates.size(); ++c) {
    const JointVisibleError& joint = still.candidates[c];
    // Float normals interpolated in float there, in double here.
    EXPECT_NEAR(joint.visible_error, literal.at(joint.node), 1e-3 * literal.at(joint.node) + 1e-3);
    if (c > 0) {
      EXPECT_LE(joint.visible_error, still.candidates[c - 1].visible_error);
    }
  }
  EXPECT_EQ(focus.node, still.candidates.front().node);
  ASSERT_TRUE(focus.visible);
  EXPECT_GT(focus.visible->visible_error, 100.0) << "the arm's bend makes eq2 err visibly";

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

  // Same eye, same axes and field: a window of the full view, inside it.
  const Camera& close = still.close_up->camera;
  EXPECT_EQ(close.position, s.view.camera.position);
  EXPECT_EQ(close.forward, s.view.camera.forward);
  EXPECT_EQ(close.right, s.view.camera.right);
  EXPECT_EQ(close.vertical_fov_deg, s.view.camera.vertical_fov_deg);
  EXPECT_EQ(close.aspect, s.view.camera.aspect);
  EXPECT_TRUE(glm::all(glm::lessThanEqual(glm::vec2(0.0f), close.window_lo)));
  EXPECT_TRUE(glm::all(glm::lessThan(close.window_lo, close.window_hi)));
  EXPECT_TRUE(glm::all(glm::lessThanEqual(close.window_hi, glm::vec2(1.0f))));
  EXPECT_LT((close.window_hi - close.window_lo).x * (close.window_hi - close.window_lo).y, 0.9f);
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
}

// The corners of the close-up's image, cast as rays and seen from the full view.
std::array<glm::vec2, 4> close_up_corners_in_full_view(const ArmScene& s, const CloseUpFrame& f) {
  const PixelRays rays(f.view.camera, f.width, f.height);
  std::array<glm::vec2, 4> corners;
  for (int c = 0; c < 4; ++c) {
    const glm::vec3 d =
        rays.direction(c & 1 ? float(f.width) : 0.0f, c & 2 ? float(f.height) : 0.0f);
    const glm::vec3 q = project_to_pixels(s.view.camera, f.view.camera.position + 10.0f * d,
                                          s.settings.width, s.settings.height);
    corners[c] = glm::vec2(q);
  }
  return corners;
}

TEST(CloseUp, TheMarkIsTheCloseUpsFrustumAndHoldsTheRegion) {
  const ArmScene s;
  const float margin = 1.08f;
  struct Case {
    glm::vec2 lo, hi;
    bool landscape;
  };
  // A wide strip, a tall one and a small square, in the full view's 160 x 120 pixels.
  for (const Case& c : {Case{{30, 50}, {110, 62}, true}, Case{{70, 10}, {82, 110}, false},
                        Case{{20, 20}, {24, 24}, false}}) {
    SCOPED_TRACE(testing::Message() << c.lo.x << "," << c.lo.y);
    const CloseUpFrame f =
        close_up_frame(s.view, s.settings.width, s.settings.height, c.lo, c.hi, margin);
    // The frustum's corners, projected into the full view, are the window's corners, and the
    // outline drawn is the whole pixels around them.
    const std::array<glm::vec2, 4> corners = close_up_corners_in_full_view(s, f);
    const glm::vec2 lo = f.window_lo, hi = f.window_hi;
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(corners[k].x, k & 1 ? hi.x : lo.x, 1e-3f) << k;
      EXPECT_NEAR(corners[k].y, k & 2 ? hi.y : lo.y, 1e-3f) << k;
    }
    EXPECT_EQ(f.mark.x, int(std::floor(lo.x)));
    EXPECT_EQ(f.mark.y, int(std::floor(lo.y)));
    EXPECT_EQ(f.mark.x + f.mark.width, int(std::ceil(hi.x)));
    EXPECT_EQ(f.mark.y + f.mark.height, int(std::ceil(hi.y)));
    // Nothing asked for is cut off, with room around it.
    EXPECT_LE(lo.x, c.lo.x - 1.0f);
    EXPECT_LE(lo.y, c.lo.y - 1.0f);
    EXPECT_GE(hi.x, c.hi.x + 1.0f);
    EXPECT_GE(hi.y, c.hi.y + 1.0f);
    // The panel keeps the full view's width and takes the window's shape, not stretched: a
    // landscape strip for the wide region, the full view's height (at most) for the others.
    EXPECT_EQ(f.width, s.settings.width);
    EXPECT_NEAR(float(f.width) / float(f.height), (hi.x - lo.x) / (hi.y - lo.y), 1e-4f);
    if (c.landscape)
      EXPECT_LT(f.height, s.settings.height / 2);
    else
      EXPECT_EQ(f.height, s.settings.height);
  }
}

TEST(CloseUp, AWindowStaysInsideTheFullView) {
  const ArmScene s;
  const int w = s.settings.width, h = s.settings.height;
  // A region as large as the view: the close-up is the whole view, not a zoom out.
  const CloseUpFrame all = close_up_frame(s.view, w, h, {0, 0}, {float(w), float(h)}, 1.08f);
  EXPECT_EQ(all.window_lo, glm::vec2(0.0f));
  EXPECT_EQ(all.window_hi, glm::vec2(float(w), float(h)));
  EXPECT_EQ(all.height, h);
  // At the border: moved inside, the region still in it.
  const CloseUpFrame edge = close_up_frame(s.view, w, h, {150, 5}, {159, 15}, 1.08f);
  EXPECT_GE(edge.window_lo.x, 0.0f);
  EXPECT_GE(edge.window_lo.y, 0.0f);
  EXPECT_LE(edge.window_hi.x, float(w));
  EXPECT_LE(edge.window_hi.y, float(h));
  EXPECT_LE(edge.window_lo.x, 150.0f);
  EXPECT_GE(edge.window_hi.x, 159.0f);
  EXPECT_LE(edge.window_lo.y, 5.0f);
  EXPECT_GE(edge.window_hi.y, 15.0f);
  // A close-up of a close-up: a window of the window, through the same rays.
  const CloseUpFrame inner =
      close_up_frame(edge.view, edge.width, edge.height, {10, 10}, {30, 20}, 1.0f);
  const glm::vec2 outer = edge.view.camera.window_hi - edge.view.camera.window_lo;
  EXPECT_GE(inner.view.camera.window_lo.x, edge.view.camera.window_lo.x);
  EXPECT_LE(inner.view.camera.window_hi.x, edge.view.camera.window_lo.x + outer.x + 1e-6f);
}

TEST(CloseUp, AutoSkipsTinyJointsAndSaysWhenNoneIsLeft) {
  const ArmScene s;
  const VisibleVertices visible = seen_by_render(s);
  const std::vector<NormalMethod> methods = {NormalMethod::kEq2};
  // The shoulder (node 1) errs most but covers 40 of 10000 pixels: under 0.5%; the elbow wins.
  std::vector<JointVisibleError> candidates(2);
  candidates[0].node = 1, candidates[0].visible_error = 1000, candidates[0].pixels = 40;
  candidates[1].node = 2, candidates[1].visible_error = 10, candidates[1].pixels = 60;
  candidates[0].lo = {10, 10}, candidates[0].hi = {20, 20};
  candidates[1].lo = {40, 40}, candidates[1].hi = {60, 50};
  const FocusChoice elbow =
      choose_focus(s.prepared, s.posed, visible, candidates, {FocusRequest::Kind::kAuto}, methods,
                   10000.0, s.view.camera, s.settings.width, s.settings.height);
  ASSERT_TRUE(elbow.focus);
  EXPECT_EQ(elbow.focus->node, 2);
  EXPECT_EQ(elbow.focus->screen_lo, glm::vec2(40, 40));
  EXPECT_EQ(elbow.focus->screen_hi, glm::vec2(60, 50));
  // Both tiny: no close-up, and the reason.
  const FocusChoice none =
      choose_focus(s.prepared, s.posed, visible, candidates, {FocusRequest::Kind::kAuto}, methods,
                   100000.0, s.view.camera, s.settings.width, s.settings.height);
  EXPECT_FALSE(none.focus);
  EXPECT_NE(none.no_focus_reason.find("no close-up"), std::string::npos);
  EXPECT_EQ(none.candidates.size(), 2u);
  // A named joint is shown whatever its size.
  const FocusChoice named =
      choose_focus(s.prepared, s.posed, visible, candidates, {FocusRequest::Kind::kJoint, 1},
                   methods, 100000.0, s.view.camera, s.settings.width, s.settings.height);
  ASSERT_TRUE(named.focus);
  EXPECT_EQ(named.focus->node, 1);
}

TEST(CloseUp, CandidatesDoNotDependOnTheThreads) {
  const ArmScene s;
  const auto candidates = [&] {
    return render_compare_still(s.scene, s.posed, s.view, default_compared_methods(), "t",
                                s.settings,
                                CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}})
        .candidates;
  };
  const std::vector<JointVisibleError> all = candidates();
  std::vector<JointVisibleError> one;
  {
    const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = candidates();
  }
  ASSERT_EQ(one.size(), all.size());
  for (std::size_t c = 0; c < all.size(); ++c) {
    EXPECT_EQ(one[c].node, all[c].node);
    EXPECT_EQ(one[c].visible_error, all[c].visible_error);  // bit for bit
    EXPECT_EQ(one[c].pixels, all[c].pixels);
    EXPECT_EQ(one[c].lo, all[c].lo);
    EXPECT_EQ(one[c].hi, all[c].hi);
  }
}

TEST(CloseUp, TheFocusRegionLiesInsideItsCloseUp) {
  const ArmScene s;
  const CompareStill still =
      render_compare_still(s.scene, s.posed, s.view, default_compared_methods(), "t", s.settings,
                           CompareStillOptions{.focus = {FocusRequest::Kind::kAuto}});
  ASSERT_TRUE(still.focus && still.close_up);
  const CloseUpFrame f =
      close_up_frame(s.view, s.settings.width, s.settings.height, still.focus->screen_lo,
                     still.focus->screen_hi, s.settings.framing.margin);
  EXPECT_EQ(f.view.camera.window_lo, still.close_up->camera.window_lo);
  EXPECT_EQ(f.view.camera.window_hi, still.close_up->camera.window_hi);
  // Every full-view pixel where the joint is seen is inside the close-up: nothing of it is cut
  // off.
  const FrameHits hits = trace_frame(s.scene, s.view, s.settings);
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(s.prepared);
  int inside = 0;
  for (std::size_t i = 0; i < hits.sample_count(); ++i) {
    if (hits.part[i] < 0) continue;
    const glm::uvec3 c = s.prepared.parts[hits.part[i]].triangles[hits.triangle[i]];
    const float w[3] = {1.0f - hits.u[i] - hits.v[i], hits.u[i], hits.v[i]};
    const int nearest = w[0] >= w[1] && w[0] >= w[2] ? 0 : w[1] >= w[2] ? 1 : 2;
    if (owners[hits.part[i]][c[nearest]] != still.focus->node) continue;
    const int pixel = int(i / std::size_t(hits.spp));
    const float x = float(pixel % s.settings.width), y = float(pixel / s.settings.width);
    EXPECT_GE(x, f.window_lo.x);
    EXPECT_LE(x + 1.0f, f.window_hi.x);
    EXPECT_GE(y, f.window_lo.y);
    EXPECT_LE(y + 1.0f, f.window_hi.y);
    ++inside;
  }
  EXPECT_GT(inside, 50);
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
  // The close-ups are the panels rendered from the close-up view, at the close-up's size.
  const PanelRect& f = two.layout.panels[5];
  EXPECT_EQ(f.width, s.settings.width);
  RenderSettings close_settings = s.settings;
  close_settings.height = f.height;
  const Image exact_close =
      render_method(s.scene, s.posed, *two.close_up, NormalMethod::kExact, close_settings);
  for (int y = 0; y < f.height; y += 5)
    for (int x = 0; x < f.width; x += 5)
      EXPECT_EQ(two.layout.image.at(f.x + x, f.y + y), exact_close.at(x, y)) << x << " " << y;
  // The first row's panels are the full view's, but on the close-up window's outline.
  const std::optional<PanelRect> mark =
      close_up_frame(s.view, s.settings.width, s.settings.height, two.focus->screen_lo,
                     two.focus->screen_hi, s.settings.framing.margin)
          .mark;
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
