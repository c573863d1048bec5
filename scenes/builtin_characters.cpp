#include "scenes/builtin_characters.h"

#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "skinning/animation.h"
#include "skinning/normal_map.h"
#include "skinning/rest_preparation.h"

namespace skinray {

namespace {

// A capsule along +y (builtin_characters.h: kCapsuleRadius, kCapsuleBoneLength): two bones,
// joined at the elbow, hemispherical caps. The skin weights blend across the elbow over
// [elbow - kCapsuleBlend, elbow + kCapsuleBlend] with smootherstep (capsule_elbow_weight), which
// is C2: the weight field, and hence the deformed surface, stays smooth enough for the exact
// normals to converge to the posed mesh's own normals under refinement.

double smootherstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}
double smootherstep_derivative(double x) {
  if (x <= 0.0 || x >= 1.0) return 0.0;
  return 30.0 * x * x * (x - 1.0) * (x - 1.0);
}

// Segments along each quarter-circle cap: the same angular step as around the circumference.
int cap_segments(int resolution) {
  return std::max(1, (resolution + 2) / 4);
}

// Rings from the bottom cap to the top: (position along the axis, ring radius); the cylinder's
// rings are 2 * resolution + 1 evenly spaced ones, resolution per bone.
std::vector<glm::dvec2> capsule_rings(int resolution) {
  const int along = 2 * resolution;
  const int cap = cap_segments(resolution);
  const double length = 2.0 * kCapsuleBoneLength;
  const double pi = std::numbers::pi;
  std::vector<glm::dvec2> rings;
  for (int j = 1; j < cap; ++j) {
    const double phi = -0.5 * pi + 0.5 * pi * j / cap;
    rings.push_back({kCapsuleRadius * std::sin(phi), kCapsuleRadius * std::cos(phi)});
  }
  for (int k = 0; k <= along; ++k) rings.push_back({length * k / along, kCapsuleRadius});
  for (int j = 1; j < cap; ++j) {
    const double phi = 0.5 * pi * j / cap;
    rings.push_back({length + kCapsuleRadius * std::sin(phi), kCapsuleRadius * std::cos(phi)});
  }
  return rings;
}

// Two counter-clockwise triangles (seen from outside) per quad between consecutive rings;
// ring_vertex(r, i) is the index of column i of ring r (i up to `around`).
template <class RingVertex>
void add_ring_quads(RestMesh& mesh, uint32_t ring_count, int around, RingVertex ring_vertex) {
  for (uint32_t r = 0; r + 1 < ring_count; ++r)
    for (int i = 0; i < around; ++i) {
      const uint32_t a0 = ring_vertex(r, i), a1 = ring_vertex(r, i + 1);
      const uint32_t b0 = ring_vertex(r + 1, i), b1 = ring_vertex(r + 1, i + 1);
      mesh.triangles.push_back({a0, a1, b1});
      mesh.triangles.push_back({a0, b1, b0});
    }
}

// Where a capsule goes: `placement` takes the shoulder's frame (the capsule along +y from the
// shoulder at the origin) to the bind pose, a rotation and a translation; the weights go to skin
// joints `upper` (the shoulder) and upper + 1 (the elbow).
struct CapsulePlacement {
  glm::dmat4 placement{1.0};
  uint16_t upper = 0;
};

// Rest mesh placed by `at`, `resolution` segments around, 2 * resolution rings along the
// cylinder (resolution per bone).
RestMesh make_capsule_mesh(int resolution, const CapsulePlacement& at) {
  const int around = resolution;
  const double length = 2.0 * kCapsuleBoneLength;
  const double pi = std::numbers::pi;

  const std::vector<glm::dvec2> rings = capsule_rings(resolution);

  RestMesh mesh;
  mesh.influences_per_vertex = 2;
  auto add_vertex = [&](glm::dvec3 p) {
    mesh.positions.push_back(glm::vec3(glm::dvec3(at.placement * glm::dvec4(p, 1.0))));
    const double w1 = capsule_elbow_weight(p.y);
    mesh.joints.insert(mesh.joints.end(), {at.upper, uint16_t(at.upper + 1)});
    mesh.weights.insert(mesh.weights.end(), {float(1.0 - w1), float(w1)});
  };
  add_vertex({0.0, -kCapsuleRadius, 0.0});  // bottom pole
  for (const glm::dvec2& ring : rings)
    for (int i = 0; i < around; ++i) {
      const double theta = 2.0 * pi * i / around;
      add_vertex({ring.y * std::sin(theta), ring.x, ring.y * std::cos(theta)});
    }
  add_vertex({0.0, length + kCapsuleRadius, 0.0});  // top pole

  // Counter-clockwise seen from outside.
  const uint32_t ring_count = uint32_t(rings.size());
  const uint32_t top = uint32_t(mesh.positions.size() - 1);
  auto ring_vertex = [&](uint32_t ring, int i) { return 1 + ring * around + uint32_t(i % around); };
  for (int i = 0; i < around; ++i)
    mesh.triangles.push_back({0u, ring_vertex(0, i + 1), ring_vertex(0, i)});
  add_ring_quads(mesh, ring_count, around, ring_vertex);
  for (int i = 0; i < around; ++i)
    mesh.triangles.push_back(
        {ring_vertex(ring_count - 1, i), ring_vertex(ring_count - 1, i + 1), top});
  return mesh;
}

// The bumps' v runs from the top pole (0) to the bottom one (1), over the capsule's height.
constexpr double kBumpTop = 2.0 * kCapsuleBoneLength + kCapsuleRadius;
constexpr double kBumpSpan = 2.0 * kCapsuleBoneLength + 2.0 * kCapsuleRadius;

// The --bumps mesh: the same rings, `resolution` + 1 columns (u = 1 repeats the first column's
// position), one pole vertex per column of the fan at (i + 1/2) / resolution, texture
// coordinates (capsule_bump_uv) and the analytic tangent d/dtheta with handedness +1.
RestMesh make_bumpy_capsule_mesh(int resolution, const CapsulePlacement& placement) {
  const int around = resolution;
  const int columns = around + 1;
  const double length = 2.0 * kCapsuleBoneLength;
  const double pi = std::numbers::pi;
  const std::vector<glm::dvec2> rings = capsule_rings(resolution);

  RestMesh mesh;
  mesh.influences_per_vertex = 2;
  mesh.tangent_source = RestMesh::TangentSource::kFile;
  auto add_vertex = [&](double theta, double y, double radius) {
    // The seam column's position is the first column's to the bit (sin 2 pi is not 0), so that
    // the two weld.
    const double at = theta >= 2.0 * pi ? 0.0 : theta;
    const glm::dvec3 p(radius * std::sin(at), y, radius * std::cos(at));
    mesh.positions.push_back(glm::vec3(glm::dvec3(placement.placement * glm::dvec4(p, 1.0))));
    const double w1 = capsule_elbow_weight(y);
    mesh.joints.insert(mesh.joints.end(), {placement.upper, uint16_t(placement.upper + 1)});
    mesh.weights.insert(mesh.weights.end(), {float(1.0 - w1), float(w1)});
    mesh.uvs.push_back(glm::vec2(capsule_bump_uv(theta, y)));
    const glm::dvec3 tangent(std::cos(at), 0.0, -std::sin(at));
    mesh.tangents.push_back(glm::vec4(glm::vec3(glm::dmat3(placement.placement) * tangent), 1.0f));
  };
  for (int i = 0; i < around; ++i)  // bottom poles
    add_vertex(2.0 * pi * (i + 0.5) / around, -kCapsuleRadius, 0.0);
  for (const glm::dvec2& ring : rings)
    for (int i = 0; i < columns; ++i) add_vertex(2.0 * pi * i / around, ring.x, ring.y);
  for (int i = 0; i < around; ++i)  // top poles
    add_vertex(2.0 * pi * (i + 0.5) / around, length + kCapsuleRadius, 0.0);

  // Counter-clockwise seen from outside, as make_capsule_mesh.
  const uint32_t ring_count = uint32_t(rings.size());
  const uint32_t top = uint32_t(around) + ring_count * uint32_t(columns);
  auto ring_vertex = [&](uint32_t ring, int i) { return uint32_t(around) + ring * columns + i; };
  for (int i = 0; i < around; ++i)
    mesh.triangles.push_back({uint32_t(i), ring_vertex(0, i + 1), ring_vertex(0, i)});
  add_ring_quads(mesh, ring_count, around, ring_vertex);
  for (int i = 0; i < around; ++i)
    mesh.triangles.push_back(
        {ring_vertex(ring_count - 1, i), ring_vertex(ring_count - 1, i + 1), top + uint32_t(i)});
  return mesh;
}

// The bumps' normal map: capsule_bump_texel at each texel's centre, 8 bits per channel as
// (c + 1) / 2 (glTF's encoding), u across and v down the image. 1024 x 512: 85 texels per ridge.
Texture bake_bump_texture() {
  constexpr int kWidth = 1024, kHeight = 512;
  const double pi = std::numbers::pi;
  Texture texture;
  texture.width = kWidth, texture.height = kHeight, texture.channels = 4;
  texture.pixels.resize(std::size_t(kWidth) * kHeight * 4);
  for (int y = 0; y < kHeight; ++y) {
    const double height = kBumpTop - kBumpSpan * (y + 0.5) / kHeight;
    for (int x = 0; x < kWidth; ++x) {
      const glm::dvec3 n = capsule_bump_texel(2.0 * pi * (x + 0.5) / kWidth, height);
      uint8_t* p = &texture.pixels[(std::size_t(y) * kWidth + x) * 4];
      for (int c = 0; c < 3; ++c) p[c] = encode_normal_channel(n[c]);
      p[3] = 255;
    }
  }
  return texture;
}

glm::vec4 quat_xyzw(glm::dvec3 axis, double degrees) {
  const glm::dquat q = glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
  return glm::vec4(float(q.x), float(q.y), float(q.z), float(q.w));
}

// Keys at 0, 1 and 2 seconds: rest, the extreme, rest (LINEAR, so the extreme is exact at 1 s).
AnimationChannel there_and_back(int node, AnimatedPath path, glm::vec4 rest, glm::vec4 extreme) {
  AnimationChannel channel;
  channel.node = node;
  channel.path = path;
  channel.interpolation = Interpolation::kLinear;
  channel.times = {0.0f, 1.0f, 2.0f};
  channel.values = {rest, extreme, rest};
  return channel;
}

// The skin of `joints` (node indices) with inverse bind matrices = inverse rest world matrices.
Skin make_skin(const Character& character, std::vector<int> joints) {
  const std::vector<glm::dmat4> rest_world =
      world_matrices(character, sample_local_transforms(character, -1, 0.0));
  Skin skin;
  skin.name = character.name + " skin";
  skin.joints = std::move(joints);
  for (int joint : skin.joints) skin.inverse_bind.push_back(glm::inverse(rest_world[joint]));
  return skin;
}

// The capsule placed by `at`, with the bumps' texture coordinates and tangents when asked for.
RestMesh capsule_mesh(int resolution, const CapsulePlacement& at, bool bumps) {
  return bumps ? make_bumpy_capsule_mesh(resolution, at) : make_capsule_mesh(resolution, at);
}

// Gives `material` the bumps' normal map, which the character holds once whoever uses it.
void add_bump_map(Character& character, std::size_t material) {
  if (character.textures.empty()) {
    character.textures.push_back(bake_bump_texture());
    character.notes.push_back("normal map: procedural bumps (rings and ridges, amplitude " +
                              std::to_string(kBumpAmplitude).substr(0, 5) + ")");
  }
  character.materials[material].normal_texcoord = 0;
  character.materials[material].normal_texture = 0;
}

// A skinned part of `character` on skin 0 with a material of its own.
void add_part(Character& character, std::string name, glm::vec4 base_color, RestMesh mesh,
              bool bumps) {
  character.materials.push_back({name, base_color, -1});
  if (bumps) add_bump_map(character, character.materials.size() - 1);
  Part part;
  part.name = std::move(name);
  part.node = 0;
  part.skin = 0;
  part.material = int(character.materials.size() - 1);
  part.mesh = std::move(mesh);
  character.parts.push_back(std::move(part));
}

// Root (centres the capsule on the origin) -> shoulder -> elbow; skin [shoulder, elbow], one
// part, one animation, one material.
Character make_two_bone_capsule(std::string name, int resolution, Animation animation,
                                glm::vec4 base_color, bool bumps) {
  Character character;
  character.name = name;
  character.source = "built-in";
  const glm::dvec3 root_offset(0.0, -kCapsuleBoneLength, 0.0);

  Node root{"root", -1, {}};
  root.rest.translation = root_offset;
  Node shoulder{"shoulder", 0, {}};
  Node elbow{"elbow", 1, {}};
  elbow.rest.translation = glm::dvec3(0.0, kCapsuleBoneLength, 0.0);
  character.nodes = {root, shoulder, elbow};
  character.skins.push_back(make_skin(character, {1, 2}));

  add_part(character, name, base_color,
           capsule_mesh(resolution, {glm::translate(glm::dmat4(1.0), root_offset), 0}, bumps),
           bumps);
  character.animations.push_back(std::move(animation));
  character.showcase_time = most_bent_time(character, 0);
  return character;
}

constexpr int kElbowNode = 2;
const glm::vec4 kRestRotation(0.0f, 0.0f, 0.0f, 1.0f);

Character make_arm(int resolution, bool bumps) {
  Animation bend;
  bend.name = "bend";
  bend.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kRotation, kRestRotation,
                                         quat_xyzw({0.0, 0.0, 1.0}, 120.0)));
  return make_two_bone_capsule("arm", resolution, std::move(bend),
                               glm::vec4(0.80f, 0.42f, 0.30f, 1.0f), bumps);  // terracotta
}

// The arm with a corrective "bulge" target, driven by a weights channel in sync with the bend
// (0 at rest, 1 at the full bend): the shape engines blend before skinning. Its NORMAL deltas
// are the exact ones at weight 1 (the normal of the fully morphed surface minus the rest
// surface's, by central differences along the smooth surface), so that at weights in between
// the blended normal is what engines use and not the true normal.
Character make_bulge(int resolution, bool bumps) {
  Animation bend;
  bend.name = "bend";
  bend.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kRotation, kRestRotation,
                                         quat_xyzw({0.0, 0.0, 1.0}, 120.0)));
  AnimationChannel bulge;
  bulge.node = 0;  // the part's node
  bulge.path = AnimatedPath::kWeights;
  bulge.interpolation = Interpolation::kLinear;
  bulge.times = {0.0f, 1.0f, 2.0f};
  bulge.weight_count = 1;
  bulge.weights = {0.0f, 1.0f, 0.0f};
  bend.channels.push_back(std::move(bulge));
  Character character = make_two_bone_capsule("bulge", resolution, std::move(bend),
                                              glm::vec4(0.62f, 0.36f, 0.58f, 1.0f), bumps);  // plum
  character.nodes[0].morph_weights = {0.0f};
  character.nodes[0].morph_target_names = {"bulge"};
  RestMesh& mesh = character.parts[0].mesh;
  const glm::dvec3 to_shoulder(0.0, kCapsuleBoneLength, 0.0);  // the root offset undone
  MorphTarget target;
  // On the cylinder the surface is straight along y and curved around: finite differences step
  // on it, along the frame of its outward normal.
  const auto on_surface = [](const glm::dvec3& q) {
    const double r = std::hypot(q.x, q.z);
    return glm::dvec3(q.x * kCapsuleRadius / r, q.y, q.z * kCapsuleRadius / r);
  };
  const auto surface_normal = [&](const glm::dvec3& p, double weight) {
    const glm::dvec3 outward = glm::normalize(glm::dvec3(p.x, 0.0, p.z));
    const TangentFrame f = tangent_frame(glm::vec3(outward));
    const double h = 1e-5;
    const auto morphed = [&](const glm::dvec3& q) {
      const glm::dvec3 x = on_surface(q);
      return x + weight * bulge_delta(x);
    };
    const glm::dvec3 t1(f.t1), t2(f.t2);
    return glm::normalize(glm::cross(morphed(p + h * t1) - morphed(p - h * t1),
                                     morphed(p + h * t2) - morphed(p - h * t2)));
  };
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::dvec3 p = glm::dvec3(mesh.positions[v]) + to_shoulder;
    const glm::dvec3 d = bulge_delta(p);
    target.positions.push_back(glm::vec3(d));
    // The mesh's rest normals are computed (face averages): the delta is the analytic surface's.
    const bool moved = d != glm::dvec3(0.0);
    target.normals.push_back(moved ? glm::vec3(surface_normal(p, 1.0) - surface_normal(p, 0.0))
                                   : glm::vec3(0.0f));
  }
  mesh.morph_targets.push_back(std::move(target));
  character.notes.push_back("morph target 'bulge' (corrective, weight in sync with the bend)");
  return character;
}

Character make_twist(int resolution, bool bumps) {
  Animation twist;
  twist.name = "twist";
  twist.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kRotation, kRestRotation,
                                          quat_xyzw({0.0, 1.0, 0.0}, 150.0)));
  return make_two_bone_capsule("twist", resolution, std::move(twist),
                               glm::vec4(0.16f, 0.50f, 0.56f, 1.0f), bumps);  // teal
}

// The forearm flattens (x wider, z thinner) while it bends a little: non-uniform scale makes
// the blend of inverse-transposes (eq. 3) differ from the inverse-transpose of the blend (eq. 2).
Character make_scale(int resolution, bool bumps) {
  Animation squash;
  squash.name = "squash";
  squash.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kRotation, kRestRotation,
                                           quat_xyzw({0.0, 0.0, 1.0}, 45.0)));
  squash.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kScale,
                                           glm::vec4(1.0f, 1.0f, 1.0f, 0.0f),
                                           glm::vec4(1.8f, 1.0f, 0.5f, 0.0f)));
  return make_two_bone_capsule("scale", resolution, std::move(squash),
                               glm::vec4(0.85f, 0.62f, 0.22f, 1.0f), bumps);  // ochre
}

// The figures ("arms", "arms-back"): a box torso centred on the root, its front facing +z
// (glTF's front), and two arms of the capsule's shape from the shoulders. The torso is wide and
// tall enough to hide an arm reaching backward from the upper back, bent down, from the front.
constexpr double kTorsoHalfWidth = 0.7, kTorsoHalfHeight = 1.0, kTorsoHalfDepth = 0.35;
constexpr double kShoulderHeight = 0.6;
// A hair's gap between an arm's pole and the torso: touching, the pole would lie on the torso's
// face, and whether it is beside, in front of or behind it would be a matter of rounding.
constexpr double kShoulderGap = 0.01;

// A box centred on the origin, every vertex wholly on skin joint `joint`: four vertices per face
// with the face's normal (hard edges, as a box has), two counter-clockwise triangles each.
RestMesh make_box_mesh(glm::dvec3 half, uint16_t joint) {
  RestMesh mesh;
  mesh.influences_per_vertex = 1;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      glm::dvec3 n(0.0), u(0.0), v(0.0);
      n[axis] = sign;
      u[(axis + (sign > 0.0 ? 1 : 2)) % 3] = 1.0;  // u x v = n
      v[(axis + (sign > 0.0 ? 2 : 1)) % 3] = 1.0;
      const uint32_t first = uint32_t(mesh.positions.size());
      for (glm::dvec2 c :
           {glm::dvec2(-1, -1), glm::dvec2(1, -1), glm::dvec2(1, 1), glm::dvec2(-1, 1)}) {
        mesh.positions.push_back(glm::vec3(half * (n + c.x * u + c.y * v)));
        mesh.normals.push_back(glm::vec3(n));
        mesh.joints.push_back(joint);
        mesh.weights.push_back(1.0f);
      }
      mesh.triangles.push_back({first, first + 1, first + 2});
      mesh.triangles.push_back({first, first + 2, first + 3});
    }
  return mesh;
}

// One arm of a figure: its shoulder's rest place and rotation (which takes the capsule's +y to
// where the arm reaches), and its elbow's bend at the end of "bend", about an axis of the
// elbow's own frame.
struct FigureArm {
  std::string side;  // "left" or "right": the character's own, as its joints are named
  glm::dvec3 shoulder;
  glm::dquat reach;
  glm::dvec3 bend_axis;
  double bend_degrees;
  glm::vec4 base_color;
};

// Rest to the bend in one second, LINEAR: the bend is exact at the end.
AnimationChannel bend_to(int node, glm::vec4 bent) {
  AnimationChannel channel;
  channel.node = node;
  channel.path = AnimatedPath::kRotation;
  channel.interpolation = Interpolation::kLinear;
  channel.times = {0.0f, 1.0f};
  channel.values = {kRestRotation, bent};
  return channel;
}

// root -> SIDE_shoulder -> SIDE_elbow per arm; one skin of all five joints (root first, then
// each arm's shoulder and elbow), a part per torso and arm, animation "bend".
Character make_figure(std::string name, const std::array<FigureArm, 2>& arms, int resolution,
                      bool bumps) {
  Character character;
  character.name = std::move(name);
  character.source = "built-in";
  character.nodes.push_back({"root", -1, {}});
  Animation bend;
  bend.name = "bend";
  for (const FigureArm& arm : arms) {
    Node shoulder{arm.side + "_shoulder", 0, {}};
    shoulder.rest.translation = arm.shoulder;
    shoulder.rest.rotation = arm.reach;
    Node elbow{arm.side + "_elbow", int(character.nodes.size()), {}};
    elbow.rest.translation = glm::dvec3(0.0, kCapsuleBoneLength, 0.0);
    character.nodes.push_back(shoulder);
    character.nodes.push_back(elbow);
    bend.channels.push_back(
        bend_to(int(character.nodes.size() - 1), quat_xyzw(arm.bend_axis, arm.bend_degrees)));
  }
  character.skins.push_back(make_skin(character, {0, 1, 2, 3, 4}));

  // The torso has no texture coordinates: the bumps are the arms' only.
  add_part(character, "torso", glm::vec4(0.42f, 0.46f, 0.55f, 1.0f),  // slate
           make_box_mesh({kTorsoHalfWidth, kTorsoHalfHeight, kTorsoHalfDepth}, 0), false);
  const std::vector<glm::dmat4> rest_world =
      world_matrices(character, sample_local_transforms(character, -1, 0.0));
  for (std::size_t a = 0; a < arms.size(); ++a) {
    const int shoulder = int(1 + 2 * a);
    add_part(character, arms[a].side + " arm", arms[a].base_color,
             capsule_mesh(resolution, {rest_world[shoulder], uint16_t(shoulder)}, bumps), bumps);
  }
  character.animations.push_back(std::move(bend));
  character.showcase_time = most_bent_time(character, 0);
  return character;
}

const glm::vec4 kLeftArmColor(0.80f, 0.42f, 0.30f, 1.0f);   // terracotta
const glm::vec4 kRightArmColor(0.16f, 0.50f, 0.56f, 1.0f);  // teal

// Hanging at the torso's side, the pole a hair from it; the elbow bends back in the yz plane, so
// that the outside of the bend faces a camera on +z (the front), the forearm reaching back
// behind the upper arm.
FigureArm hanging_arm(std::string side, double bend_degrees, glm::vec4 base_color) {
  const double x = side == "left" ? 1.0 : -1.0;  // the character's left is +x facing +z
  const glm::dvec3 shoulder(x * (kTorsoHalfWidth + kCapsuleRadius + kShoulderGap), kShoulderHeight,
                            0.0);
  // +y to -y about z; the elbow's +x is then the world's -x, and a turn about it by minus the
  // angle takes the forearm (its +y, down) backward, toward -z.
  return {std::move(side),
          shoulder,
          glm::angleAxis(glm::radians(180.0), glm::dvec3(0, 0, 1)),
          glm::dvec3(1.0, 0.0, 0.0),
          -bend_degrees,
          base_color};
}

// Left 120, right 30 degrees: two joints of clearly different error for a close-up to tell apart.
Character make_arms(int resolution, bool bumps) {
  return make_figure(
      "arms",
      {hanging_arm("left", 120.0, kLeftArmColor), hanging_arm("right", 30.0, kRightArmColor)},
      resolution, bumps);
}

// The left arm reaches back (-z) from the upper back, its pole a hair behind it, and bends down
// 120 degrees in the yz plane, staying behind the torso: from the front none of it shows.
Character make_arms_back(int resolution, bool bumps) {
  const glm::dvec3 shoulder(0.5 * kTorsoHalfWidth, kShoulderHeight,
                            -(kTorsoHalfDepth + kCapsuleRadius + kShoulderGap));
  // +y to -z about x; the elbow's +x is the world's, and a turn about it by -120 degrees takes
  // the forearm down (the elbow's +z is the world's +y).
  const FigureArm left{"left",
                       shoulder,
                       glm::angleAxis(glm::radians(-90.0), glm::dvec3(1, 0, 0)),
                       glm::dvec3(1.0, 0.0, 0.0),
                       -120.0,
                       kLeftArmColor};
  return make_figure("arms-back", {left, hanging_arm("right", 30.0, kRightArmColor)}, resolution,
                     bumps);
}

// The capsule wholly on one joint, which swings it 90 degrees about its end: every vertex has one
// influence of weight 1, its weight gradients are zero, and every method's normal is the same
// rotation of the rest normal.
Character make_rigid(int resolution, bool bumps) {
  Character character;
  character.name = "rigid";
  character.source = "built-in";
  const glm::dvec3 root_offset(0.0, -kCapsuleBoneLength, 0.0);
  Node root{"root", -1, {}};
  root.rest.translation = root_offset;
  character.nodes = {root, Node{"shoulder", 0, {}}};
  character.skins.push_back(make_skin(character, {1}));

  RestMesh mesh =
      capsule_mesh(resolution, {glm::translate(glm::dmat4(1.0), root_offset), 0}, bumps);
  mesh.influences_per_vertex = 1;
  mesh.joints.assign(mesh.positions.size(), 0);
  mesh.weights.assign(mesh.positions.size(), 1.0f);
  add_part(character, "rigid", glm::vec4(0.55f, 0.60f, 0.30f, 1.0f),  // olive
           std::move(mesh), bumps);

  Animation swing;
  swing.name = "swing";
  swing.channels.push_back(
      there_and_back(1, AnimatedPath::kRotation, kRestRotation, quat_xyzw({0.0, 0.0, 1.0}, 90.0)));
  character.animations.push_back(std::move(swing));
  character.showcase_time = most_bent_time(character, 0);
  return character;
}

std::string valid_names() {
  std::string names;
  for (const std::string& n : builtin_character_names()) names += (names.empty() ? "" : ", ") + n;
  return names;
}

}  // namespace

std::vector<std::string> builtin_character_names() {
  return {"arm", "twist", "scale", "arms", "arms-back", "rigid", "bulge"};
}

// The "bulge" target's displacement: along the cylinder's rest normal, on the inside of the bend
// (-x, where the forearm folds), over the upper arm below the elbow; zero on the caps. A C2 bump
// in both directions, so that the morphed surface is smooth for finite differences.
glm::dvec3 bulge_delta(const glm::dvec3& shoulder_frame_position) {
  const glm::dvec3 p = shoulder_frame_position;
  const double along = (p.y - kBulgeCentre) / kBulgeHalfLength;
  if (std::abs(along) >= 1.0) return glm::dvec3(0.0);
  const double radius = std::hypot(p.x, p.z);
  if (!(radius > 0.0)) return glm::dvec3(0.0);
  const glm::dvec3 outward(p.x / radius, 0.0, p.z / radius);
  const double side = 0.5 * (1.0 - outward.x);  // 1 on the inside (-x), 0 on the outside
  const double profile = std::pow(1.0 - along * along, 3.0);
  return kBulgeAmplitude * profile * side * side * outward;
}

double capsule_elbow_weight(double y) {
  return smootherstep((y - (kCapsuleBoneLength - kCapsuleBlend)) / (2.0 * kCapsuleBlend));
}

CapsuleBump capsule_bump(double theta, double y) {
  // Rings: 16 along the cylinder; ridges: 12 around; faded out over 0.2 before each cap.
  constexpr double kRings = 16.0, kRidges = 12.0, kFade = 0.2, kMargin = 0.05;
  const double length = 2.0 * kCapsuleBoneLength;
  const double k = 2.0 * std::numbers::pi * kRings / length;
  const double lo = (y - kMargin) / kFade, hi = (length - kMargin - y) / kFade;
  const double window = smootherstep(lo) * smootherstep(hi);
  const double dwindow = (smootherstep_derivative(lo) * smootherstep(hi) -
                          smootherstep(lo) * smootherstep_derivative(hi)) /
                         kFade;
  const double pattern = 0.5 * std::cos(k * y) + 0.5 * std::cos(kRidges * theta);
  const double a = kBumpAmplitude;
  return {a * window * pattern, a * window * (-0.5 * kRidges * std::sin(kRidges * theta)),
          a * (dwindow * pattern + window * (-0.5 * k * std::sin(k * y)))};
}

glm::dvec3 capsule_bump_texel(double theta, double y) {
  // Surface (r + h)(sin, 0, cos) + y: d/dtheta = (r + h) t + h_theta n', d/dy = b + h_y n',
  // their cross product over (r + h) is n' - h_y b - h_theta / (r + h) t.
  const CapsuleBump bump = capsule_bump(theta, y);
  return glm::normalize(glm::dvec3(-bump.dh_dtheta / (kCapsuleRadius + bump.h), -bump.dh_dy, 1.0));
}

glm::dvec2 capsule_bump_uv(double theta, double y) {
  return {theta / (2.0 * std::numbers::pi), (kBumpTop - y) / kBumpSpan};
}

Character make_builtin_character(std::string_view name, int resolution,
                                 const BuiltinOptions& options) {
  if (resolution < 3 || resolution > 1024)
    throw InputError("built-in character '" + std::string(name) + "': resolution " +
                     std::to_string(resolution) +
                     " is outside 3..1024 (built-ins: " + valid_names() + ")");
  if (name == "arm") return make_arm(resolution, options.bumps);
  if (name == "twist") return make_twist(resolution, options.bumps);
  if (name == "scale") return make_scale(resolution, options.bumps);
  if (name == "arms") return make_arms(resolution, options.bumps);
  if (name == "arms-back") return make_arms_back(resolution, options.bumps);
  if (name == "rigid") return make_rigid(resolution, options.bumps);
  if (name == "bulge") return make_bulge(resolution, options.bumps);
  throw InputError("unknown built-in character '" + std::string(name) +
                   "' (valid: " + valid_names() + ")");
}

}  // namespace skinray
