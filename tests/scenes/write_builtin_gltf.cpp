// skinray_write_builtin_gltf NAME RESOLUTION OUT.gltf: a built-in character as a plain skinned
// glTF (nodes, skin, meshes with POSITION, NORMAL, JOINTS_n, WEIGHTS_n and indices, animations;
// no materials), its buffer as OUT.bin beside it. Test-only: it makes the input that
// tests/data/compressed/regenerate_meshopt.sh compresses with gltfpack and gltf-transform.
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenes/builtin_characters.h"
#include "skinning/posing.h"

namespace {

using nlohmann::json;

// One buffer; each array a tightly packed bufferView and accessor.
class GltfWriter {
 public:
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "skinray_write_builtin_gltf"}}}};
  std::vector<uint8_t> bin;

  int add(const void* data, std::size_t count, int component_type, const char* type,
          std::size_t element_size, bool normalized = false, const float* min = nullptr,
          const float* max = nullptr) {
    while (bin.size() % 4) bin.push_back(0);
    doc["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", count * element_size}});
    const auto* bytes = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), bytes, bytes + count * element_size);
    json accessor = {{"bufferView", doc["bufferViews"].size() - 1},
                     {"componentType", component_type},
                     {"count", count},
                     {"type", type}};
    if (normalized) accessor["normalized"] = true;
    if (min) accessor["min"] = {min[0], min[1], min[2]};
    if (max) accessor["max"] = {max[0], max[1], max[2]};
    doc["accessors"].push_back(accessor);
    return static_cast<int>(doc["accessors"].size()) - 1;
  }
};

constexpr int kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;

// `normals`: the mesh's, or where it has none (procedural parts are smooth by design) the
// rest normals preparation computed; a glTF primitive without NORMAL would be flat shaded.
json write_mesh(GltfWriter& out, const skinray::RestMesh& mesh,
                const std::vector<glm::vec3>& normals) {
  const std::size_t n = mesh.positions.size();
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (const glm::vec3& p : mesh.positions)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  json attributes;
  attributes["POSITION"] = out.add(mesh.positions.data(), n, kFloat, "VEC3", 12, false, lo, hi);
  attributes["NORMAL"] = out.add(normals.data(), n, kFloat, "VEC3", 12);
  const int k = mesh.influences_per_vertex;
  for (int set = 0; set * 4 < k; ++set) {  // JOINTS_n/WEIGHTS_n: influences 4n..4n+3, zero-padded
    std::vector<uint16_t> joints(4 * n, 0);
    std::vector<float> weights(4 * n, 0.0f);
    for (std::size_t v = 0; v < n; ++v)
      for (int i = 0; i < 4 && 4 * set + i < k; ++i) {
        joints[4 * v + i] = mesh.joints[v * k + 4 * set + i];
        weights[4 * v + i] = mesh.weights[v * k + 4 * set + i];
      }
    attributes["JOINTS_" + std::to_string(set)] =
        out.add(joints.data(), n, kUnsignedShort, "VEC4", 8);
    attributes["WEIGHTS_" + std::to_string(set)] = out.add(weights.data(), n, kFloat, "VEC4", 16);
  }
  const int indices =
      out.add(mesh.triangles.data(), 3 * mesh.triangles.size(), kUnsignedInt, "SCALAR", 4);
  return {{"attributes", attributes}, {"indices", indices}};
}

void write_character(const skinray::Character& c, const std::filesystem::path& path) {
  GltfWriter out;
  json& doc = out.doc;
  for (const skinray::Node& node : c.nodes) {
    json n = {{"name", node.name}};
    if (node.rest.matrix) {
      for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) n["matrix"].push_back((*node.rest.matrix)[col][row]);
    } else {
      const auto& t = node.rest;
      n["translation"] = {t.translation.x, t.translation.y, t.translation.z};
      n["rotation"] = {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w};
      n["scale"] = {t.scale.x, t.scale.y, t.scale.z};
    }
    doc["nodes"].push_back(n);
  }
  for (std::size_t i = 0; i < c.nodes.size(); ++i)
    if (c.nodes[i].parent >= 0) doc["nodes"][c.nodes[i].parent]["children"].push_back(i);
  for (const skinray::Skin& skin : c.skins) {
    std::vector<float> matrices;
    for (const glm::dmat4& m : skin.inverse_bind)
      for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) matrices.push_back(static_cast<float>(m[col][row]));
    doc["skins"].push_back({{"joints", skin.joints},
                            {"inverseBindMatrices",
                             out.add(matrices.data(), skin.joints.size(), kFloat, "MAT4", 64)}});
  }
  // One mesh and one node per part: a skinned part's node is a root (glTF ignores its
  // transform), a rigid one's a child of the part's node.
  const skinray::PreparedCharacter prepared = skinray::prepare_character(c);
  for (std::size_t p = 0; p < c.parts.size(); ++p) {
    const skinray::Part& part = c.parts[p];
    std::vector<glm::vec3> normals = part.mesh.normals;
    if (normals.empty()) {
      const skinray::PreparedMesh& mesh = prepared.parts[p];
      if (mesh.vertex_count != part.mesh.positions.size())
        throw std::runtime_error(part.name + ": preparation split vertices; cannot write it");
      for (std::size_t v = 0; v < mesh.vertex_count; ++v)
        normals.push_back({mesh.nx[v], mesh.ny[v], mesh.nz[v]});
    }
    doc["meshes"].push_back(
        {{"name", part.name}, {"primitives", {write_mesh(out, part.mesh, normals)}}});
    json node = {{"name", part.name}, {"mesh", doc["meshes"].size() - 1}};
    if (part.skin >= 0) node["skin"] = part.skin;
    doc["nodes"].push_back(node);
    if (part.skin < 0) doc["nodes"][part.node]["children"].push_back(doc["nodes"].size() - 1);
  }
  for (std::size_t i = 0; i < doc["nodes"].size(); ++i)
    if (i >= c.nodes.size() ? c.parts[i - c.nodes.size()].skin >= 0 : c.nodes[i].parent < 0)
      doc["scenes"][0]["nodes"].push_back(i);
  doc["scene"] = 0;
  for (const skinray::Animation& animation : c.animations) {
    json a = {{"name", animation.name}};
    for (const skinray::AnimationChannel& channel : animation.channels) {
      const bool rotation = channel.path == skinray::AnimatedPath::kRotation;
      std::vector<float> values;
      for (const glm::vec4& v : channel.values)
        for (int k = 0; k < (rotation ? 4 : 3); ++k) values.push_back(v[k]);
      const int input = out.add(channel.times.data(), channel.times.size(), kFloat, "SCALAR", 4);
      float lo = channel.times.front(), hi = channel.times.back();
      out.doc["accessors"][input]["min"] = {lo};
      out.doc["accessors"][input]["max"] = {hi};
      const int output = out.add(values.data(), channel.values.size(), kFloat,
                                 rotation ? "VEC4" : "VEC3", rotation ? 16 : 12);
      const char* interpolation = channel.interpolation == skinray::Interpolation::kStep ? "STEP"
                                  : channel.interpolation == skinray::Interpolation::kCubicSpline
                                      ? "CUBICSPLINE"
                                      : "LINEAR";
      a["samplers"].push_back(
          {{"input", input}, {"output", output}, {"interpolation", interpolation}});
      const char* target = rotation                                        ? "rotation"
                           : channel.path == skinray::AnimatedPath::kScale ? "scale"
                                                                           : "translation";
      a["channels"].push_back({{"sampler", a["samplers"].size() - 1},
                               {"target", {{"node", channel.node}, {"path", target}}}});
    }
    doc["animations"].push_back(a);
  }
  while (out.bin.size() % 4) out.bin.push_back(0);
  const std::filesystem::path bin = std::filesystem::path(path).replace_extension(".bin");
  doc["buffers"] = {{{"byteLength", out.bin.size()}, {"uri", bin.filename().string()}}};
  std::ofstream(bin, std::ios::binary)
      .write(reinterpret_cast<const char*>(out.bin.data()), out.bin.size());
  std::ofstream(path) << doc.dump(1) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s NAME RESOLUTION OUT.gltf\n", argv[0]);
    return 2;
  }
  try {
    write_character(skinray::make_builtin_character(argv[1], std::stoi(argv[2])), argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
