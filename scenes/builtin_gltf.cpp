#include "scenes/builtin_gltf.h"

#include <array>
#include <map>
#include <stdexcept>
#include <string>

#include <glm/gtc/type_ptr.hpp>

namespace skinray {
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

// A target's deltas as accessors. Where one target of the primitive has an attribute, every
// target gets it (zeros where it has none): three.js reads a missing one as the base attribute.
nlohmann::json morph_targets(GltfWriter& file, const RestMesh& mesh) {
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
    return file.add_data(values, kGltfFloat, "VEC3");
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

}  // namespace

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

GltfWriter builtin_to_gltf(const Character& character, const BuiltinGltfOptions& options) {
  GltfWriter file;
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
         {"inverseBindMatrices", file.add_data(inverse_bind, kGltfFloat, "MAT4")}});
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
    attributes["POSITION"] = file.add_data(positions, kGltfFloat, "VEC3");
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    file.accessor(attributes["POSITION"])["min"] = {lo.x, lo.y, lo.z};
    file.accessor(attributes["POSITION"])["max"] = {hi.x, hi.y, hi.z};
    if (!normals.empty()) attributes["NORMAL"] = file.add_data(normals, kGltfFloat, "VEC3");
    if (!mesh.tangents.empty()) {
      std::vector<float> tangents;
      for (const glm::vec4& t : mesh.tangents)
        tangents.insert(tangents.end(), {t.x, t.y, t.z, t.w});
      attributes["TANGENT"] = file.add_data(tangents, kGltfFloat, "VEC4");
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
      attributes["JOINTS_0"] = file.add_data(joints, kGltfUnsignedShort, "VEC4");
      attributes["WEIGHTS_0"] = file.add_data(weights, kGltfFloat, "VEC4");
    }
    nlohmann::json primitive = {{"attributes", attributes},
                                {"indices", file.add_data(indices, kGltfUnsignedInt, "SCALAR")},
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
        const int input = file.add_data(channel.times, kGltfFloat, "SCALAR");
        file.accessor(input)["min"] = {channel.times.front()};
        file.accessor(input)["max"] = {channel.times.back()};
        samplers.push_back({{"input", input},
                            {"output", file.add_data(channel.weights, kGltfFloat, "SCALAR")},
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
      const int input = file.add_data(channel.times, kGltfFloat, "SCALAR");
      file.accessor(input)["min"] = {channel.times.front()};
      file.accessor(input)["max"] = {channel.times.back()};
      samplers.push_back({{"input", input},
                          {"output", file.add_data(values, kGltfFloat, rotation ? "VEC4" : "VEC3")},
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

}  // namespace skinray
