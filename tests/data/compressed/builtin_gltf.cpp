// builtin_gltf [--unskinned] [--lean] NAME RESOLUTION OUT.gltf: writes a built-in character (its
// nodes, skin, meshes with positions, normals, tangents, JOINTS_0/WEIGHTS_0, indices and morph
// targets, and its animations, weights channels included) as a glTF file with a data-URI buffer,
// so that the glTF tools (gltf-transform, gltfpack, three.js) can read it.
//   --unskinned  no skin and no JOINTS_0/WEIGHTS_0: each mesh on a plain child of its part's
//                node (a morph-only character, as the three.js animals are)
//   --lean       a second target "lean" on every morphing part (a shear, with its exact normal
//                deltas), default weight 0.5, keyed by the weights channels: two targets blend
// Test-only: tests/data/compressed/regenerate*.sh and tests/data/morph/regenerate.sh run it.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>

#include <glm/gtc/type_ptr.hpp>

#include "scenes/builtin_characters.h"
#include "tests/scenes/gltf_test_file.h"

using namespace skinray;

namespace {

const char* interpolation_name(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::kStep:
      return "STEP";
    case Interpolation::kCubicSpline:
      return "CUBICSPLINE";
    default:
      return "LINEAR";
  }
}

// The mesh's normals, or (the built-ins have none: skinray computes them) area-weighted over
// the surface welded by position, as skinray would: so that the file is shaded as the built-in.
std::vector<glm::vec3> smooth_normals(const RestMesh& mesh) {
  if (!mesh.normals.empty()) return mesh.normals;
  std::map<std::array<float, 3>, glm::vec3> welded;
  auto key = [&](uint32_t v) {
    return std::array<float, 3>{mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z};
  };
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::vec3 area_normal = glm::cross(mesh.positions[t.y] - mesh.positions[t.x],
                                             mesh.positions[t.z] - mesh.positions[t.x]);
    for (int c = 0; c < 3; ++c) welded[key(t[c])] += area_normal;
  }
  std::vector<glm::vec3> normals;
  for (uint32_t v = 0; v < mesh.positions.size(); ++v)
    normals.push_back(glm::normalize(welded[key(v)]));
  return normals;
}

struct WriteOptions {
  bool unskinned = false;
};

// The "lean" target on every part with targets: d(p) = S (p - c), S shearing x by 0.15 (y - c_y)
// about the mesh's centre c. The map p + d(p) is affine, so its normal is exactly
// normalize((I + S)^-T n) and its tangent (I + S) t: deltas a test can trust at any weight.
// Weights channels get a second column: 0.25, 0.75, 0 at their three keys, or 0 elsewhere.
void add_lean_target(Character& character) {
  glm::mat3 shear(1.0f);
  shear[1][0] = 0.15f;  // column y, row x
  const glm::mat3 normal_map = glm::transpose(glm::inverse(shear));
  std::set<int> nodes;
  for (Part& part : character.parts) {
    RestMesh& mesh = part.mesh;
    if (mesh.morph_targets.empty()) continue;
    nodes.insert(part.node);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 centre = 0.5f * (lo + hi);
    const std::vector<glm::vec3> normals = smooth_normals(mesh);
    MorphTarget lean;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      lean.positions.push_back(shear * (mesh.positions[v] - centre) - (mesh.positions[v] - centre));
      lean.normals.push_back(glm::normalize(normal_map * normals[v]) - normals[v]);
      if (!mesh.tangents.empty()) {
        const glm::vec3 t(mesh.tangents[v]);
        lean.tangents.push_back(shear * t - t);
      }
    }
    mesh.morph_targets.push_back(std::move(lean));
  }
  for (int n : nodes) {
    character.nodes[n].morph_weights.push_back(0.5f);
    character.nodes[n].morph_target_names.push_back("lean");
  }
  for (Animation& animation : character.animations)
    for (AnimationChannel& channel : animation.channels) {
      if (channel.path != AnimatedPath::kWeights || !nodes.count(channel.node)) continue;
      const std::size_t count = channel.weight_count;
      const std::size_t entries = channel.weights.size() / count;
      const bool cubic = channel.interpolation == Interpolation::kCubicSpline;
      std::vector<float> widened;
      for (std::size_t e = 0; e < entries; ++e) {
        widened.insert(widened.end(), channel.weights.begin() + e * count,
                       channel.weights.begin() + (e + 1) * count);
        const std::size_t key = cubic ? e / 3 : e;
        const bool value = !cubic || e % 3 == 1;
        const float keyed[] = {0.25f, 0.75f, 0.0f};
        widened.push_back(value && key < 3 ? keyed[key] : 0.0f);
      }
      channel.weights = std::move(widened);
      ++channel.weight_count;
    }
}

// A target's deltas as accessors. Where one target of the primitive has an attribute, every
// target gets it (zeros where it has none): three.js reads a missing one as the base attribute.
nlohmann::json morph_targets(test::GltfFile& file, const RestMesh& mesh) {
  bool any_normals = false, any_tangents = false;
  for (const MorphTarget& target : mesh.morph_targets) {
    any_normals |= !target.normals.empty();
    any_tangents |= !target.tangents.empty() && !mesh.tangents.empty();
  }
  const auto add = [&](const std::vector<glm::vec3>& deltas) {
    std::vector<float> values;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      const glm::vec3 d = deltas.empty() ? glm::vec3(0.0f) : deltas.at(v);
      values.insert(values.end(), {d.x, d.y, d.z});
    }
    return file.add_data(values, test::kFloat, "VEC3");
  };
  nlohmann::json targets = nlohmann::json::array();
  for (const MorphTarget& target : mesh.morph_targets) {
    nlohmann::json out;
    out["POSITION"] = add(target.positions);
    // glTF requires min and max on POSITION, the targets' too.
    glm::vec3 lo(target.positions.empty() ? 0.0f : 1e30f), hi(-lo);
    for (const glm::vec3& d : target.positions) lo = glm::min(lo, d), hi = glm::max(hi, d);
    file.accessor(out["POSITION"])["min"] = {lo.x, lo.y, lo.z};
    file.accessor(out["POSITION"])["max"] = {hi.x, hi.y, hi.z};
    if (any_normals) out["NORMAL"] = add(target.normals);
    if (any_tangents) out["TANGENT"] = add(target.tangents);
    targets.push_back(out);
  }
  return targets;
}

test::GltfFile to_gltf(const Character& character, const WriteOptions& options) {
  test::GltfFile file;
  nlohmann::json& doc = file.doc;
  doc["nodes"] = nlohmann::json::array();
  std::vector<int> roots;
  for (std::size_t n = 0; n < character.nodes.size(); ++n) {
    const Node& node = character.nodes[n];
    nlohmann::json out = {{"name", node.name.empty() ? "node" + std::to_string(n) : node.name}};
    if (node.rest.matrix) {
      const double* m = glm::value_ptr(*node.rest.matrix);
      out["matrix"] = std::vector<double>(m, m + 16);
    } else {
      const auto& r = node.rest;
      out["translation"] = {r.translation.x, r.translation.y, r.translation.z};
      out["rotation"] = {r.rotation.x, r.rotation.y, r.rotation.z, r.rotation.w};
      out["scale"] = {r.scale.x, r.scale.y, r.scale.z};
    }
    doc["nodes"].push_back(out);
    if (node.parent < 0) roots.push_back(static_cast<int>(n));
  }
  for (std::size_t n = 0; n < character.nodes.size(); ++n)
    if (const int parent = character.nodes[n].parent; parent >= 0)
      doc["nodes"][parent]["children"].push_back(n);
  for (const Skin& skin : character.skins) {
    if (options.unskinned) break;
    std::vector<float> inverse_bind;
    for (const glm::dmat4& m : skin.inverse_bind)
      for (int i = 0; i < 16; ++i) inverse_bind.push_back(float(glm::value_ptr(m)[i]));
    doc["skins"].push_back(
        {{"joints", skin.joints},
         {"inverseBindMatrices", file.add_data(inverse_bind, test::kFloat, "MAT4")}});
  }
  std::vector<int> mesh_nodes;  // per part: the node that holds its mesh
  for (const Part& part : character.parts) {
    const RestMesh& mesh = part.mesh;
    const bool skinned = part.skin >= 0 && !options.unskinned;
    std::vector<float> positions, normals, weights;
    std::vector<uint16_t> joints;
    std::vector<uint32_t> indices;
    for (const glm::vec3& p : mesh.positions) positions.insert(positions.end(), {p.x, p.y, p.z});
    for (const glm::vec3& n : smooth_normals(mesh)) normals.insert(normals.end(), {n.x, n.y, n.z});
    for (const glm::uvec3& t : mesh.triangles) indices.insert(indices.end(), {t.x, t.y, t.z});
    nlohmann::json attributes;
    attributes["POSITION"] = file.add_data(positions, test::kFloat, "VEC3");
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    file.accessor(attributes["POSITION"])["min"] = {lo.x, lo.y, lo.z};
    file.accessor(attributes["POSITION"])["max"] = {hi.x, hi.y, hi.z};
    if (!normals.empty()) attributes["NORMAL"] = file.add_data(normals, test::kFloat, "VEC3");
    if (!mesh.tangents.empty()) {
      std::vector<float> tangents;
      for (const glm::vec4& t : mesh.tangents)
        tangents.insert(tangents.end(), {t.x, t.y, t.z, t.w});
      attributes["TANGENT"] = file.add_data(tangents, test::kFloat, "VEC4");
    }
    const int K = mesh.influences_per_vertex;
    if (K > 4) throw std::runtime_error(part.name + ": more than four influences a vertex");
    if (skinned && K > 0) {
      // The four largest influences as JOINTS_0/WEIGHTS_0 (the built-ins carry at most four).
      for (std::size_t v = 0; v < mesh.positions.size(); ++v)
        for (int k = 0; k < 4; ++k) {
          joints.push_back(k < K ? mesh.joints[v * K + k] : 0);
          weights.push_back(k < K ? mesh.weights[v * K + k] : 0.0f);
        }
      attributes["JOINTS_0"] = file.add_data(joints, test::kUnsignedShort, "VEC4");
      attributes["WEIGHTS_0"] = file.add_data(weights, test::kFloat, "VEC4");
    }
    nlohmann::json primitive = {{"attributes", attributes},
                                {"indices", file.add_data(indices, test::kUnsignedInt, "SCALAR")},
                                {"mode", 4}};
    nlohmann::json out_mesh = {{"name", part.name}};
    if (!mesh.morph_targets.empty()) {
      primitive["targets"] = morph_targets(file, mesh);
      // The node's weights and names belong to the mesh in glTF (its default weights).
      const Node& owner = character.nodes.at(part.node);
      std::vector<float> weights = owner.morph_weights;
      weights.resize(mesh.morph_targets.size(), 0.0f);
      out_mesh["weights"] = weights;
      if (!owner.morph_target_names.empty())
        out_mesh["extras"]["targetNames"] = owner.morph_target_names;
    }
    out_mesh["primitives"] = {primitive};
    doc["meshes"].push_back(out_mesh);
    nlohmann::json node = {{"name", part.name}, {"mesh", doc["meshes"].size() - 1}};
    mesh_nodes.push_back(static_cast<int>(doc["nodes"].size()));
    if (skinned) {
      node["skin"] = part.skin;
      roots.push_back(static_cast<int>(doc["nodes"].size()));
      doc["nodes"].push_back(node);
    } else {
      doc["nodes"][part.node]["children"].push_back(doc["nodes"].size());
      doc["nodes"].push_back(node);
    }
  }
  for (const Animation& animation : character.animations) {
    nlohmann::json channels = nlohmann::json::array(), samplers = nlohmann::json::array();
    for (const AnimationChannel& channel : animation.channels) {
      if (channel.path == AnimatedPath::kWeights) {
        // A built-in keys its part's node; in glTF the node that holds the mesh is keyed.
        const int input = file.add_data(channel.times, test::kFloat, "SCALAR");
        file.accessor(input)["min"] = {channel.times.front()};
        file.accessor(input)["max"] = {channel.times.back()};
        samplers.push_back({{"input", input},
                            {"output", file.add_data(channel.weights, test::kFloat, "SCALAR")},
                            {"interpolation", interpolation_name(channel.interpolation)}});
        bool keyed = false;
        for (std::size_t p = 0; p < character.parts.size(); ++p) {
          const Part& part = character.parts[p];
          if (part.node != channel.node || part.mesh.morph_targets.empty()) continue;
          if (part.mesh.morph_targets.size() != std::size_t(channel.weight_count))
            throw std::runtime_error(part.name + ": weights channel of another target count");
          channels.push_back({{"sampler", samplers.size() - 1},
                              {"target", {{"node", mesh_nodes[p]}, {"path", "weights"}}}});
          keyed = true;
        }
        if (!keyed) throw std::runtime_error("weights channel of a node without targets");
        continue;
      }
      const bool rotation = channel.path == AnimatedPath::kRotation;
      std::vector<float> values;
      for (const glm::vec4& v : channel.values) {
        values.insert(values.end(), {v.x, v.y, v.z});
        if (rotation) values.push_back(v.w);
      }
      const int input = file.add_data(channel.times, test::kFloat, "SCALAR");
      file.accessor(input)["min"] = {channel.times.front()};
      file.accessor(input)["max"] = {channel.times.back()};
      samplers.push_back(
          {{"input", input},
           {"output", file.add_data(values, test::kFloat, rotation ? "VEC4" : "VEC3")},
           {"interpolation", interpolation_name(channel.interpolation)}});
      const char* path = rotation                               ? "rotation"
                         : channel.path == AnimatedPath::kScale ? "scale"
                                                                : "translation";
      channels.push_back(
          {{"sampler", samplers.size() - 1}, {"target", {{"node", channel.node}, {"path", path}}}});
    }
    doc["animations"].push_back(
        {{"name", animation.name}, {"channels", channels}, {"samplers", samplers}});
  }
  doc["scenes"] = {{{"nodes", roots}}};
  doc["scene"] = 0;
  return file;
}

}  // namespace

int main(int argc, char** argv) {
  WriteOptions options;
  bool lean = false;
  int first = 1;
  for (; first < argc && std::string_view(argv[first]).starts_with("--"); ++first) {
    const std::string_view flag = argv[first];
    if (flag == "--unskinned") {
      options.unskinned = true;
    } else if (flag == "--lean") {
      lean = true;
    } else {
      first = argc;  // unknown flag: usage
    }
  }
  if (argc - first != 3) {
    std::fprintf(stderr, "usage: builtin_gltf [--unskinned] [--lean] NAME RESOLUTION OUT.gltf\n");
    return 2;
  }
  Character character = make_builtin_character(argv[first], std::atoi(argv[first + 1]));
  if (lean) add_lean_target(character);
  to_gltf(character, options).write_gltf(argv[first + 2]);
  return 0;
}
