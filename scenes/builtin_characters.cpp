#include "scenes/builtin_characters.h"

#include <cmath>
#include <numbers>

#include <glm/gtc/quaternion.hpp>

#include "skinning/animation.h"

namespace skinray {

namespace {

// A capsule along +y: two bones of `bone_length` each, joined at the elbow, hemispherical caps.
// The skin weights blend across the elbow over [elbow - blend, elbow + blend] with smootherstep,
// which is C2: the weight field, and hence the deformed surface, stays smooth enough for the
// exact normals to converge to the posed mesh's own normals under refinement.
struct CapsuleShape {
  double radius = 0.25;
  double bone_length = 1.0;
  double blend = 0.25;  // half-width of the weight transition, comparable to the radius
};

double smootherstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

// Segments along each quarter-circle cap: the same angular step as around the circumference.
int cap_segments(int resolution) {
  return std::max(1, (resolution + 2) / 4);
}

// Rest mesh in the skeleton's local frame (shoulder at the origin), `resolution` segments
// around, 2 * resolution rings along the cylinder (resolution per bone).
RestMesh make_capsule_mesh(const CapsuleShape& shape, int resolution, glm::dvec3 offset) {
  const int around = resolution;
  const int along = 2 * resolution;
  const int cap = cap_segments(resolution);
  const double length = 2.0 * shape.bone_length;
  const double pi = std::numbers::pi;

  // Rings from the bottom cap to the top: (position along the axis, ring radius).
  std::vector<glm::dvec2> rings;
  for (int j = 1; j < cap; ++j) {
    const double phi = -0.5 * pi + 0.5 * pi * j / cap;
    rings.push_back({shape.radius * std::sin(phi), shape.radius * std::cos(phi)});
  }
  for (int k = 0; k <= along; ++k) rings.push_back({length * k / along, shape.radius});
  for (int j = 1; j < cap; ++j) {
    const double phi = 0.5 * pi * j / cap;
    rings.push_back({length + shape.radius * std::sin(phi), shape.radius * std::cos(phi)});
  }

  RestMesh mesh;
  mesh.influences_per_vertex = 2;
  auto add_vertex = [&](glm::dvec3 p) {
    mesh.positions.push_back(glm::vec3(p + offset));
    const double w1 = smootherstep((p.y - (shape.bone_length - shape.blend)) / (2.0 * shape.blend));
    mesh.joints.insert(mesh.joints.end(), {0, 1});
    mesh.weights.insert(mesh.weights.end(), {float(1.0 - w1), float(w1)});
  };
  add_vertex({0.0, -shape.radius, 0.0});  // bottom pole
  for (const glm::dvec2& ring : rings)
    for (int i = 0; i < around; ++i) {
      const double theta = 2.0 * pi * i / around;
      add_vertex({ring.y * std::sin(theta), ring.x, ring.y * std::cos(theta)});
    }
  add_vertex({0.0, length + shape.radius, 0.0});  // top pole

  // Counter-clockwise seen from outside.
  const uint32_t ring_count = uint32_t(rings.size());
  const uint32_t top = uint32_t(mesh.positions.size() - 1);
  auto ring_vertex = [&](uint32_t ring, int i) { return 1 + ring * around + uint32_t(i % around); };
  for (int i = 0; i < around; ++i)
    mesh.triangles.push_back({0u, ring_vertex(0, i + 1), ring_vertex(0, i)});
  for (uint32_t r = 0; r + 1 < ring_count; ++r)
    for (int i = 0; i < around; ++i) {
      const uint32_t a0 = ring_vertex(r, i), a1 = ring_vertex(r, i + 1);
      const uint32_t b0 = ring_vertex(r + 1, i), b1 = ring_vertex(r + 1, i + 1);
      mesh.triangles.push_back({a0, a1, b1});
      mesh.triangles.push_back({a0, b1, b0});
    }
  for (int i = 0; i < around; ++i)
    mesh.triangles.push_back(
        {ring_vertex(ring_count - 1, i), ring_vertex(ring_count - 1, i + 1), top});
  return mesh;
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

// Root (centres the capsule on the origin) -> shoulder -> elbow; skin [shoulder, elbow] with
// inverse bind matrices = inverse rest world matrices, one part, one animation, one material.
Character make_two_bone_capsule(std::string name, int resolution, const CapsuleShape& shape,
                                Animation animation, glm::vec4 base_color) {
  Character character;
  character.name = name;
  character.source = "built-in";
  const glm::dvec3 root_offset(0.0, -shape.bone_length, 0.0);

  Node root{"root", -1, {}};
  root.rest.translation = root_offset;
  Node shoulder{"shoulder", 0, {}};
  Node elbow{"elbow", 1, {}};
  elbow.rest.translation = glm::dvec3(0.0, shape.bone_length, 0.0);
  character.nodes = {root, shoulder, elbow};

  const std::vector<glm::dmat4> rest_world =
      world_matrices(character, sample_local_transforms(character, -1, 0.0));
  Skin skin;
  skin.name = name + " skin";
  skin.joints = {1, 2};
  for (int joint : skin.joints) skin.inverse_bind.push_back(glm::inverse(rest_world[joint]));
  character.skins.push_back(skin);

  character.materials.push_back({name, base_color, -1});
  Part part;
  part.name = name;
  part.node = 0;
  part.skin = 0;
  part.material = 0;
  part.mesh = make_capsule_mesh(shape, resolution, root_offset);
  character.parts.push_back(std::move(part));

  character.animations.push_back(std::move(animation));
  character.showcase_time = most_bent_time(character, 0);
  return character;
}

constexpr int kElbowNode = 2;
const glm::vec4 kRestRotation(0.0f, 0.0f, 0.0f, 1.0f);

Character make_arm(int resolution) {
  Animation bend;
  bend.name = "bend";
  bend.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kRotation, kRestRotation,
                                         quat_xyzw({0.0, 0.0, 1.0}, 120.0)));
  return make_two_bone_capsule("arm", resolution, {}, std::move(bend),
                               glm::vec4(0.80f, 0.42f, 0.30f, 1.0f));  // terracotta
}

Character make_twist(int resolution) {
  Animation twist;
  twist.name = "twist";
  twist.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kRotation, kRestRotation,
                                          quat_xyzw({0.0, 1.0, 0.0}, 150.0)));
  return make_two_bone_capsule("twist", resolution, {}, std::move(twist),
                               glm::vec4(0.16f, 0.50f, 0.56f, 1.0f));  // teal
}

// The forearm flattens (x wider, z thinner) while it bends a little: non-uniform scale makes
// the blend of inverse-transposes (eq. 3) differ from the inverse-transpose of the blend (eq. 2).
Character make_scale(int resolution) {
  Animation squash;
  squash.name = "squash";
  squash.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kRotation, kRestRotation,
                                           quat_xyzw({0.0, 0.0, 1.0}, 45.0)));
  squash.channels.push_back(there_and_back(kElbowNode, AnimatedPath::kScale,
                                           glm::vec4(1.0f, 1.0f, 1.0f, 0.0f),
                                           glm::vec4(1.8f, 1.0f, 0.5f, 0.0f)));
  return make_two_bone_capsule("scale", resolution, {}, std::move(squash),
                               glm::vec4(0.85f, 0.62f, 0.22f, 1.0f));  // ochre
}

std::string valid_names() {
  std::string names;
  for (const std::string& n : builtin_character_names()) names += (names.empty() ? "" : ", ") + n;
  return names;
}

}  // namespace

std::vector<std::string> builtin_character_names() {
  return {"arm", "twist", "scale"};
}

Character make_builtin_character(std::string_view name, int resolution) {
  if (resolution < 3 || resolution > 1024)
    throw InputError("built-in character '" + std::string(name) + "': resolution " +
                     std::to_string(resolution) +
                     " is outside 3..1024 (built-ins: " + valid_names() + ")");
  if (name == "arm") return make_arm(resolution);
  if (name == "twist") return make_twist(resolution);
  if (name == "scale") return make_scale(resolution);
  throw InputError("unknown built-in character '" + std::string(name) +
                   "' (valid: " + valid_names() + ")");
}

}  // namespace skinray
