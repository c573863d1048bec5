// The default still points at the right place at the right moment (renderer/study.h): the time
// of the worst error, the character's front unless its worst joint is hidden there, the close-up
// on the joint with the most visible error; methods that agree share a panel; flipped normals
// are hatched. On the built-in figures, whose answers are known by construction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "renderer/facing.h"
#include "renderer/figures/compare_still.h"
#include "renderer/study.h"
#include "renderer/tracing/frame_renderer.h"
#include "scenes/builtin_characters.h"
#include "skinning/joint_regions.h"
#include "skinning/method_agreement.h"
#include "skinning/worst_time.h"

namespace skinray {
namespace {

CharacterRequest builtin(const std::string& scene) {
  CharacterRequest request;
  request.scene = scene;
  return request;
}

RenderSettings small_settings() {
  RenderSettings s;
  s.width = 200, s.height = 150, s.spp = 2;
  s.auto_size = false;
  return s;
}

// A still as `compare` makes it by default: worst time, auto facing, auto close-up.
struct DefaultStill {
  explicit DefaultStill(const std::string& scene)
      : study({.character = builtin(scene),
               .settings = small_settings(),
               .panels = 10,
               .error_panels = 2,
               .stats = true,
               .focus = "auto",
               .facing = "auto"}),
        still(render_compare_still(*study.pose().scene, study.pose().posed, study.view(),
                                   default_compared_methods(), study.title(), study.settings(),
                                   {.focus = study.focus()})) {}
  Study study;
  CompareStill still;
  std::string focus_joint() const { return still.focus ? still.focus->joint : "(none)"; }
};

bool on_left_arm(const std::string& joint) {
  return joint == "left_shoulder" || joint == "left_elbow";
}

TEST(WorstView, TheFigureIsSeenFromTheFrontAndTheCloseUpIsOnTheLeftArm) {
  const DefaultStill s("arms");
  // The bend grows to its end: the worst error is at the last key, found within one sample.
  EXPECT_EQ(s.study.loaded().time_rule, TimeRule::kWorst);
  EXPECT_NEAR(s.study.loaded().time, 1.0, 1.0 / 63.0);
  ASSERT_TRUE(s.study.facing());
  EXPECT_EQ(s.study.facing()->side, "front");
  EXPECT_NEAR(s.study.facing()->azimuth_deg, 0.0f, 1e-3f);
  EXPECT_NEAR(s.study.settings().framing.azimuth_deg, 0.0f, 1e-3f);
  // The 120-degree elbow, not the 30-degree one: its bend's error is on the left arm's joints.
  EXPECT_TRUE(on_left_arm(s.focus_joint())) << s.focus_joint();
  ASSERT_GE(s.still.candidates.size(), 4u);
  double left = 0.0, right = 0.0;
  for (const JointVisibleError& joint : s.still.candidates) {
    const std::string name = joint_label(*s.study.prepared().character, joint.node);
    (on_left_arm(name) ? left : right) += joint.visible_error;
  }
  EXPECT_GT(left, 3.0 * right);
}

TEST(WorstView, AHiddenLeftArmTurnsTheViewAndIsStillPicked) {
  const DefaultStill front("arms");
  const DefaultStill hidden("arms-back");
  ASSERT_TRUE(hidden.study.facing());
  EXPECT_NE(hidden.study.facing()->side, "front") << hidden.study.facing()->why;
  EXPECT_NE(hidden.study.settings().framing.azimuth_deg,
            front.study.settings().framing.azimuth_deg);
  EXPECT_NE(hidden.study.facing()->why.find("hidden from the front"), std::string::npos)
      << hidden.study.facing()->why;
  EXPECT_TRUE(on_left_arm(hidden.focus_joint())) << hidden.focus_joint();
  // From the front, the left arm is behind the torso: --facing front shows the right arm.
  Study from_front({.character = builtin("arms-back"),
                    .settings = small_settings(),
                    .panels = 10,
                    .error_panels = 2,
                    .focus = "auto",
                    .facing = "front"});
  const CompareStill still = render_compare_still(
      *from_front.pose().scene, from_front.pose().posed, from_front.view(),
      default_compared_methods(), "t", from_front.settings(), {.focus = from_front.focus()});
  ASSERT_TRUE(still.focus);
  EXPECT_FALSE(on_left_arm(still.focus->joint)) << still.focus->joint;
}

TEST(WorstView, TheFrontTurnsWithTheRootsYaw) {
  Character arms = make_builtin_character("arms");
  // The root turns 90 degrees about +Y over the bend: +Z, the front, to +X.
  AnimationChannel turn;
  turn.node = 0;
  turn.path = AnimatedPath::kRotation;
  turn.times = {0.0f, 1.0f};
  const float s = std::sqrt(0.5f);
  turn.values = {glm::vec4(0, 0, 0, 1), glm::vec4(0, s, 0, s)};
  arms.animations[0].channels.push_back(turn);
  EXPECT_NEAR(front_azimuth_deg(arms, 0, 0.0), 0.0f, 1e-3f);
  EXPECT_NEAR(front_azimuth_deg(arms, 0, 0.5), 45.0f, 1e-3f);
  EXPECT_NEAR(front_azimuth_deg(arms, 0, 1.0), 90.0f, 1e-3f);  // the camera on +X
  // The camera at that azimuth looks at the front: along minus the front's direction.
  CameraFraming framing;
  framing.azimuth_deg = front_azimuth_deg(arms, 0, 1.0);
  framing.elevation_deg = 0.0f;
  const glm::dvec3 front = front_direction(arms, 0, 1.0);
  EXPECT_NEAR(glm::dot(glm::dvec3(camera_axes(framing).forward), front), -1.0, 1e-6);
  arms.front_faces_minus_z = true;  // a VRM 0.x avatar
  EXPECT_NEAR(std::abs(front_azimuth_deg(arms, 0, 1.0)), 90.0f, 1e-3f);
  EXPECT_NEAR(std::abs(front_azimuth_deg(arms, 0, 0.0)), 180.0f, 1e-3f);
}

TEST(WorstView, FacingSidesTurnFromTheFront) {
  const Character arms = make_builtin_character("arms");
  const float front = front_azimuth_deg(arms, 0, 1.0);
  EXPECT_NEAR(front, 0.0f, 1e-4f);  // glTF's front, +Z, and the root does not turn
  for (const auto& [name, turn] : {std::pair{"front", 0.0f}, std::pair{"left", 90.0f},
                                   std::pair{"back", 180.0f}, std::pair{"right", 270.0f}}) {
    Study study(
        {.character = builtin("arms"), .settings = small_settings(), .panels = 1, .facing = name});
    ASSERT_TRUE(study.facing());
    EXPECT_EQ(study.facing()->side, name);
    EXPECT_NEAR(study.settings().framing.azimuth_deg, front + turn, 1e-3f) << name;
  }
  EXPECT_THROW(parse_facing("up", "--facing"), InputError);
}

TEST(WorstView, ARigidSkinIsOnePanelAndSaysSo) {
  const DefaultStill s("rigid");
  EXPECT_TRUE(s.still.rigid_skin);
  ASSERT_EQ(s.still.agreeing.size(), 1u);
  EXPECT_EQ(s.still.agreeing[0].size(), 3u);  // exact, eq2, eq3
  EXPECT_EQ(s.still.agreement_note, "rigid skin: every method gives the same normals");
  EXPECT_EQ(s.still.layout.panels.size(), 1u);
  EXPECT_TRUE(s.still.errors.empty());
  EXPECT_FALSE(s.still.focus);
  EXPECT_TRUE(s.still.layout.color_bars.empty());
}

TEST(WorstView, Eq3AndBlendedShareAPanelWithoutBoneScales) {
  Study study({.character = builtin("arm"), .settings = small_settings(), .panels = 10});
  const std::vector<NormalMethod> compared = {NormalMethod::kEq2, NormalMethod::kEq3,
                                              NormalMethod::kBlended};
  const CompareStill still = render_compare_still(*study.pose().scene, study.pose().posed,
                                                  study.view(), compared, "t", study.settings());
  // The arm's bones only rotate: eq3's inverse-transposes are the matrices themselves.
  EXPECT_LE(largest_angle_between(study.prepared(), study.pose().posed, NormalMethod::kEq3,
                                  NormalMethod::kBlended),
            kAgreementDeg);
  ASSERT_EQ(still.agreeing.size(), 3u);
  EXPECT_EQ(still.agreeing[2],
            (std::vector<NormalMethod>{NormalMethod::kEq3, NormalMethod::kBlended}));
  EXPECT_EQ(still.agreement_note, "eq3 = blended here: no bone scales");
  EXPECT_EQ(still.layout.panels.size(), 5u);  // exact, eq2, eq3 = blended, and two errors
  ASSERT_EQ(still.errors.size(), 2u);
  EXPECT_EQ(still.errors[1].method, NormalMethod::kEq3);
  // A scaled bone parts them.
  Study scaled({.character = builtin("scale"), .settings = small_settings(), .panels = 10});
  const CompareStill apart = render_compare_still(*scaled.pose().scene, scaled.pose().posed,
                                                  scaled.view(), compared, "t", scaled.settings());
  EXPECT_EQ(apart.agreeing.size(), 4u);
  EXPECT_EQ(apart.layout.panels.size(), 7u);
}

TEST(WorstView, FlippedNormalsAreHatchedAndCounted) {
  Study study({.character = builtin("arm"), .settings = small_settings(), .panels = 2});
  // eq2's normals turned around: every hit sample is 180 degrees off.
  PosedCharacter flipped = study.pose().posed;
  for (PosedPart& part : flipped.parts) {
    const Vec3Soa& exact = part.normals[method_index(NormalMethod::kExact)];
    Vec3Soa& eq2 = part.normals[method_index(NormalMethod::kEq2)];
    for (std::size_t v = 0; v < exact.size(); ++v)
      eq2.x[v] = -exact.x[v], eq2.y[v] = -exact.y[v], eq2.z[v] = -exact.z[v];
  }
  RenderSettings settings = study.settings();
  settings.auto_error_max = false;
  settings.error_max_deg = 30.0f;
  const PanelSpec spec{PanelSpec::Kind::kError, NormalMethod::kEq2, NormalMethod::kExact};
  const RenderedPanels rendered =
      render_panels(*study.pose().scene, flipped, study.view(), settings, std::span(&spec, 1));
  const PanelImage& panel = rendered.panels[0];
  const Colormap colormap;
  int magenta = 0, top = 0, hit = 0;
  for (int y = 0; y < settings.height; ++y)
    for (int x = 0; x < settings.width; ++x) {
      const float deg = panel.pixel_values[std::size_t(y) * settings.width + x];
      if (std::isnan(deg)) continue;
      const bool whole = glm::length(panel.image.at(x, y) - glm::vec3(1, 0, 1)) < 1e-5f ||
                         glm::length(panel.image.at(x, y) - colormap(1.0f)) < 1e-5f;
      if (!whole) continue;  // an edge pixel, partly background
      ++hit;
      EXPECT_NEAR(deg, 180.0f, 1e-2f);
      const bool on_line = ((x + y) / 3) % 2 == 0;
      const glm::vec3 expected = on_line ? glm::vec3(1, 0, 1) : colormap(1.0f);
      EXPECT_LT(glm::length(panel.image.at(x, y) - expected), 1e-5f) << x << " " << y;
      (on_line ? magenta : top) += 1;
    }
  EXPECT_GT(hit, 1000);
  EXPECT_GT(magenta, hit / 3);
  EXPECT_GT(top, hit / 3);
  // Every hit sample is flipped: the panel counts them all, in pixels.
  EXPECT_DOUBLE_EQ(panel.flipped_pixels, double(rendered.hit_samples) / settings.spp);
}

}  // namespace
}  // namespace skinray
