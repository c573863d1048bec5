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

// The survey's square panel side: enough pixels that a joint's share is measured, few enough to
// be cheap.
constexpr int kSurveySide = 192;

// A camera at `azimuth` (and the framing's elevation and field of view) on the sphere around
// `bounds` at the distance that fits the sphere in its view: the same scale from every side.
Camera sphere_camera(const Bounds& bounds, CameraFraming framing, float azimuth) {
  framing.azimuth_deg = azimuth;
  const CameraAxes axes = camera_axes(framing);
  const float radius = std::max(0.5f * glm::length(bounds.extent()), 1e-6f);
  const float half_fov = 0.5f * glm::radians(framing.vertical_fov_deg);
  Camera camera;
  camera.forward = axes.forward, camera.right = axes.right, camera.up = axes.up;
  camera.vertical_fov_deg = framing.vertical_fov_deg;
  camera.aspect = 1.0f;
  camera.position = bounds.center() +
                    axes.to_camera * (radius * std::max(framing.margin, 1.0f) / std::sin(half_fov));
  return camera;
}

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

std::string_view facing_name(Facing facing) {
  switch (facing) {
    case Facing::kAuto:
      return "auto";
    case Facing::kFront:
      return "front";
    case Facing::kBack:
      return "back";
    case Facing::kLeft:
      return "left";
    case Facing::kRight:
      return "right";
  }
  return "auto";
}

float front_azimuth_deg(const Character& character, int animation, double time) {
  const glm::dvec3 front = front_direction(character, animation, time);
  // Azimuth a puts the camera at (sin a, ., cos a) from the centre: on the front's side.
  return float(glm::degrees(std::atan2(front.x, front.z)));
}

FacingChoice choose_facing(Facing rule, const LoadedCharacter& loaded, const RayScene& scene,
                           const PosedCharacter& posed, const Bounds& bounds,
                           const RenderSettings& settings, SkinningModel skinning) {
  const float front_azimuth = front_azimuth_deg(loaded.character, loaded.animation, loaded.time);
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
  survey.width = survey.height = kSurveySide;
  survey.spp = 1;
  survey.shading.shadows = false;
  for (std::size_t side = 0; side < kSides.size(); ++side) {
    // Primary rays only: no lights.
    const FrameView view{sphere_camera(bounds, settings.framing, front_azimuth + 45.0f * side), {}};
    VisibleErrorTally tally(scene, posed, first_approximation(skinning));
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
