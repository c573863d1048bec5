// Where a still is seen from (--facing): the character's front, or the side that shows its worst
// error. The front is glTF's +Z (VRM 0.x: -Z) turned by the skeleton root's yaw at the still's
// time (skinning/worst_time.h front_direction), so a dancer who turns is still seen from the
// front; `auto` keeps the front unless the joint with the worst visible error is hidden from it.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "renderer/tracing/ray_scene.h"
#include "renderer/tracing/render_settings.h"
#include "scenes/character_request.h"
#include "skinning/base/bounds.h"
#include "skinning/character.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

enum class Facing { kAuto, kFront, kBack, kLeft, kRight };

// "auto", "front", "back", "left", "right"; throws InputError naming `option` and the choices
// for any other text.
Facing parse_facing(std::string_view text, const std::string& option);
// The text parse_facing reads: "auto", "front", ...
std::string_view facing_name(Facing facing);

// The camera azimuth (CameraFraming: around +Y, 0 on +Z looking along -Z) that looks at the
// character's front at `time`.
float front_azimuth_deg(const Character& character, int animation, double time);

// auto keeps the front while it sees at least this share of the pixels the worst joint covers
// from the side that sees most of it: the joint is not hidden.
inline constexpr double kFrontShareKept = 0.25;

struct FacingChoice {
  Facing rule = Facing::kAuto;
  float azimuth_deg = 0.0f;        // what the camera uses
  float front_azimuth_deg = 0.0f;  // the character's front
  std::string side;                // "front", "front-left", "left", ... "front-right"
  std::string why;                 // one line: what decided it
};

// The azimuth for `rule`: front (front_azimuth_deg of `loaded` at its time), back, left (the
// character's left side: front + 90 degrees) or right; for kAuto, 8 views around the character
// (front + k 45 degrees at settings' elevation and field of view, the eye at one distance from
// the centre of `bounds`' sphere so that every side is seen at one scale, a low resolution,
// primary rays only) tally the visible error of the first approximation of `skinning`
// (first_approximation(), renderer/tracing/visible_error.h); the joint with the largest visible
// error in any view is the worst; the front is kept unless that joint is hidden there (fewer
// than kFrontShareKept of the pixels it covers from the side that sees most of it), else the
// side where its visible error is largest is taken. `posed` (whose scene is `scene`) must hold
// exact's normals and the first approximation's.
FacingChoice choose_facing(Facing rule, const LoadedCharacter& loaded, const RayScene& scene,
                           const PosedCharacter& posed, const Bounds& bounds,
                           const RenderSettings& settings, SkinningModel skinning);

}  // namespace skinray
