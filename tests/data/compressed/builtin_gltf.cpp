// builtin_gltf NAME RESOLUTION OUT.gltf: writes a built-in character (its nodes, skin, meshes
// with positions, normals, JOINTS_0/WEIGHTS_0 and indices, and its animations) as a glTF file
// with a data-URI buffer, so that the glTF tools (gltf-transform draco) can compress it.
// Test-only: regenerate.sh runs it to make the committed Draco variants.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>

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

test::GltfFile to_gltf(const Character& character) {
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
    std::vector<float> inverse_bind;
    for (const glm::dmat4& m : skin.inverse_bind)
      for (int i = 0; i < 16; ++i) inverse_bind.push_back(float(glm::value_ptr(m)[i]));
    doc["skins"].push_back(
        {{"joints", skin.joints},
         {"inverseBindMatrices", file.add_data(inverse_bind, test::kFloat, "MAT4")}});
  }
  for (const Part& part : character.parts) {
    const RestMesh& mesh = part.mesh;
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
    const int K = mesh.influences_per_vertex;
    if (K > 4) throw std::runtime_error(part.name + ": more than four influences a vertex");
    if (part.skin >= 0 && K > 0) {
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
    doc["meshes"].push_back({{"name", part.name}, {"primitives", {primitive}}});
    nlohmann::json node = {{"name", part.name}, {"mesh", doc["meshes"].size() - 1}};
    if (part.skin >= 0) {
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
  if (argc != 4) {
    std::fprintf(stderr, "usage: builtin_gltf NAME RESOLUTION OUT.gltf\n");
    return 2;
  }
  const Character character = make_builtin_character(argv[1], std::atoi(argv[2]));
  to_gltf(character).write_gltf(argv[3]);
  return 0;
}
