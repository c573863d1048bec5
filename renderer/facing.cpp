#include "renderer/facing.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/visible_error.h"
#include "skinning/base/input_error.h"
#include "skinning/joint_regions.h"
#include "skinning/worst_time.h"

namespace skinray {

namespace {

// The eight views of kAuto, from the front turning towards the character's left.
constexpr std::array<const char*, 8> kSides = {"front", "front-left", "left",  "back-left",
                                               "back",  "back-right", "right", "front-right"};

// The survey's square panel: enough pixels that a joint's share is measured, few enough to be
// cheap.
constexpr int kSurveyPixels = 192 * 192;

}  // namespace

Facing parse_facing(std::string_view text, const std::string& option) {
  if (text == "auto") return Facing::kAuto;
  if (text == "front") return Facing::kFront;
  if (text == "back") return Facing::kBack;
  if (text == "left") return Facing::kLeft;
  if (text == "right") return Facing::kRight;
  throw InputError(option + " '" + std::string(text) +
                   "': expected auto, front, back, left or right");
}

float front_azimuth_deg(const Character& character, int animation, double time) {
  const glm::dvec3 front = front_direction(character, animation, time);
  // Azimuth a puts the camera at (sin a, ., cos a) from the centre: on the front's side.
  return float(glm::degrees(std::atan2(front.x, front.z)));
}

FacingChoice choose_facing(Facing rule, float front_azimuth, const RayScene& scene,
                           const PosedCharacter& posed, const Bounds& bounds,
                           const RenderSettings& settings, NormalMethod method) {
  FacingChoice choice;
  choice.rule = rule;
  choice.front_azimuth_deg = front_azimuth;
  const auto take = [&](int side, std::string why) {
    choice.side = kSides[side];
    choice.azimuth_deg = front_azimuth + 45.0f * float(side);
    choice.why = std::move(why);
    return choice;
  };
  switch (rule) {
    case Facing::kFront:
      return take(0, "--facing front");
    case Facing::kLeft:
      return take(2, "--facing left");
    case Facing::kBack:
      return take(4, "--facing back");
    case Facing::kRight:
      return take(6, "--facing right");
    case Facing::kAuto:
      break;
  }

  // Per side, per joint node: its visible error and the pixels it covers.
  std::array<std::map<int, JointVisibleError>, kSides.size()> seen;
  RenderSettings survey = settings;
  survey.width = survey.height = int(std::lround(std::sqrt(double(kSurveyPixels))));
  survey.spp = 1;
  survey.shading.shadows = false;
  // Framed on the bounds' sphere, the same size from every side: a side that sees the figure
  // narrower is not magnified into more pixels of error.
  const float radius = 0.5f * glm::length(bounds.extent());
  const Bounds sphere{bounds.center() - glm::vec3(radius), bounds.center() + glm::vec3(radius)};
  for (std::size_t side = 0; side < kSides.size(); ++side) {
    survey.framing.azimuth_deg = front_azimuth + 45.0f * float(side);
    FrameView view = make_frame_view(sphere, survey);
    view.lights.clear();  // primary rays only
    VisibleErrorTally tally(scene, posed, method);
    tally.add(trace_frame(scene, view, survey));
    for (const JointVisibleError& joint : tally.ranked()) seen[side][joint.node] = joint;
  }
  // The worst joint: the largest visible error from any side, and the side that shows it.
  int worst = -1, best_side = 0;
  double worst_error = 0.0, most_pixels = 0.0;
  for (std::size_t side = 0; side < kSides.size(); ++side)
    for (const auto& [node, joint] : seen[side])
      if (joint.visible_error > worst_error)
        worst = node, worst_error = joint.visible_error, best_side = int(side);
  if (worst < 0) return take(0, "auto: no visible error from any side, the front");
  for (const auto& views : seen)
    if (views.count(worst)) most_pixels = std::max(most_pixels, views.at(worst).pixels);
  const std::string name = joint_label(*scene.prepared().character, worst);
  const double front_pixels = seen[0].count(worst) ? seen[0].at(worst).pixels : 0.0;
  char why[256];
  if (front_pixels >= kFrontShareKept * most_pixels) {
    std::snprintf(why, sizeof why, "auto: the front sees %s (%.0f%% of its most pixels)",
                  name.c_str(), 100.0 * front_pixels / most_pixels);
    return take(0, why);
  }
  std::snprintf(why, sizeof why,
                "auto: %s is hidden from the front (%.0f%% of its most pixels): from the %s, "
                "which shows its error most",
                name.c_str(), 100.0 * front_pixels / most_pixels, kSides[best_side]);
  return take(best_side, why);
}

}  // namespace skinray
