// Procedural characters that need no file: smooth, with an animation, and a tessellation
// parameter so tests can refine them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "skinning/character.h"

namespace skinray {

inline constexpr std::string_view kDefaultBuiltinCharacter = "arm";
inline constexpr int kDefaultBuiltinResolution = 48;

// "arm", "twist", "scale": the capsule below, its elbow bending, twisting, scaling.
// "arms", "arms-back": a figure facing +z (glTF's front) for which-joint tests: a box torso
//   1.4 x 2 x 0.7 on joint "root", centred on the origin, and two arms of the capsule's shape
//   from shoulders at y = 0.6, joints "left_shoulder", "left_elbow" (the character's left, +x)
//   and "right_shoulder", "right_elbow" (-x). Animation "bend" (0 to 1 s, LINEAR) bends the
//   left elbow 120 degrees and the right one 30. In "arms" both arms hang at the torso's sides
//   and the elbows bend back (-z) in the yz plane; in "arms-back" the right arm does so, and the
//   left arm reaches back (-z) from the upper back and bends down in the yz plane, hidden behind
//   the torso from the front at every time.
// "bulge": the arm with a morph target "bulge" (bulge_delta below) whose weight follows the bend
//   (a weights channel of animation "bend": 0, 1, 0 at 0, 1, 2 s), with the exact normal deltas
//   of the fully morphed surface.
// "rigid": the capsule wholly on one joint ("shoulder", one influence per vertex), which
//   animation "swing" turns 90 degrees: every normal method agrees.
std::vector<std::string> builtin_character_names();

struct BuiltinOptions {
  // A normal map of small rings and ridges (capsule_bump), baked analytically in the capsule's
  // tangent frame (u around, v along from the top; tangent along u, handedness +1), with texture
  // coordinates and those tangents on the mesh (a seam column and one pole copy per column).
  bool bumps = false;
};

// `resolution`: segments around the circumference (16..128 must work; rings along the length
// scale with it). Throws InputError for an unknown name or a resolution outside 3..1024.
Character make_builtin_character(std::string_view name, int resolution = kDefaultBuiltinResolution,
                                 const BuiltinOptions& options = {});

// The built-ins' shape, for tests that need the continuous surface: a capsule of radius
// kCapsuleRadius along +y in the skeleton's frame, the shoulder at y = 0, the elbow at
// y = kCapsuleBoneLength, the cylinder from 0 to 2 kCapsuleBoneLength (the character's root
// moves it down by one bone length). The elbow bone's weight is capsule_elbow_weight(y).
inline constexpr double kCapsuleRadius = 0.25;
inline constexpr double kCapsuleBoneLength = 1.0;
inline constexpr double kCapsuleBlend = 0.25;  // half-width of the weight transition
double capsule_elbow_weight(double y);

// The "bulge" target: a displacement along the rest normal of up to kBulgeAmplitude, on the
// inside of the bend (-x) around y = kBulgeCentre over +-kBulgeHalfLength, in the skeleton's
// frame (the capsule's shoulder at the origin); zero on the caps. C2 everywhere.
inline constexpr double kBulgeAmplitude = 0.06;
inline constexpr double kBulgeCentre = 0.7;
inline constexpr double kBulgeHalfLength = 0.45;
glm::dvec3 bulge_delta(const glm::dvec3& shoulder_frame_position);

// The displacement the bumps' normal map stands for: h along the rest normal of the cylinder at
// angle theta (position (r sin theta, y, r cos theta)) and height y, and its derivatives; zero
// on the caps. Rings along y and ridges around, amplitude kBumpAmplitude.
inline constexpr double kBumpAmplitude = 0.003;
struct CapsuleBump {
  double h = 0.0, dh_dtheta = 0.0, dh_dy = 0.0;
};
CapsuleBump capsule_bump(double theta, double y);
// The rest normal of the displaced cylinder in the frame (t, b, n') = (d/dtheta, +y, outward):
// the normal map's texel, unit.
glm::dvec3 capsule_bump_texel(double theta, double y);
// The bumps' texture coordinates of a point of the capsule at angle theta (radians, 0..2 pi)
// and height y: u = theta / 2 pi, v from 0 at the top pole to 1 at the bottom one.
glm::dvec2 capsule_bump_uv(double theta, double y);

}  // namespace skinray
