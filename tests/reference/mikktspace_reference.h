// The reference MikkTSpace tangents (tests/reference/mikktspace_tangents.js writes the JSON):
// each mesh as an unindexed triangle soup of float32 attributes, with the tangent the
// reference code gives every corner.
#pragma once

#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "skinning/character.h"

namespace skinray::test {

struct ReferenceMesh {
  std::string name;
  std::vector<glm::vec3> positions, normals;  // 3 per triangle, unindexed
  std::vector<glm::vec2> uvs;
  std::vector<glm::vec4> tangents;  // expected, glTF handedness
};

inline std::vector<ReferenceMesh> reference_meshes() {
  const std::string path =
      std::string(SKINRAY_SOURCE_DIR) + "/tests/reference/mikktspace_tangents.json";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  const nlohmann::json json = nlohmann::json::parse(in);
  std::vector<ReferenceMesh> meshes;
  for (const auto& m : json.at("meshes")) {
    ReferenceMesh mesh;
    mesh.name = m.at("name");
    const auto p = m.at("positions").get<std::vector<float>>();
    const auto n = m.at("normals").get<std::vector<float>>();
    const auto uv = m.at("uvs").get<std::vector<float>>();
    const auto t = m.at("tangents").get<std::vector<float>>();
    for (std::size_t c = 0; c < p.size() / 3; ++c) {
      mesh.positions.emplace_back(p[3 * c], p[3 * c + 1], p[3 * c + 2]);
      mesh.normals.emplace_back(n[3 * c], n[3 * c + 1], n[3 * c + 2]);
      mesh.uvs.emplace_back(uv[2 * c], uv[2 * c + 1]);
      mesh.tangents.emplace_back(t[4 * c], t[4 * c + 1], t[4 * c + 2], t[4 * c + 3]);
    }
    meshes.push_back(std::move(mesh));
  }
  return meshes;
}

// The soup as one vertex per corner, or indexed with equal corners shared (as a glTF exporter
// writes it).
inline RestMesh rest_mesh(const ReferenceMesh& reference, bool indexed) {
  RestMesh mesh;
  std::map<std::tuple<float, float, float, float, float, float, float, float>, uint32_t> index;
  std::vector<uint32_t> corner_vertex;
  for (std::size_t c = 0; c < reference.positions.size(); ++c) {
    const glm::vec3 p = reference.positions[c], n = reference.normals[c];
    const glm::vec2 uv = reference.uvs[c];
    const auto key = std::make_tuple(p.x, p.y, p.z, n.x, n.y, n.z, uv.x, uv.y);
    auto it = indexed ? index.find(key) : index.end();
    if (it == index.end()) {
      const uint32_t v = static_cast<uint32_t>(mesh.positions.size());
      mesh.positions.push_back(p);
      mesh.normals.push_back(n);
      mesh.uvs.push_back(uv);
      it = index.insert_or_assign(key, v).first;
    }
    corner_vertex.push_back(it->second);
  }
  for (std::size_t t = 0; t < corner_vertex.size() / 3; ++t)
    mesh.triangles.emplace_back(corner_vertex[3 * t], corner_vertex[3 * t + 1],
                                corner_vertex[3 * t + 2]);
  return mesh;
}

// Each corner's tangent within 1e-4 per component of the reference's, its sign exactly.
inline void expect_reference_tangents(const ReferenceMesh& reference,
                                      const std::vector<glm::vec4>& corners,
                                      const std::string& how) {
  ASSERT_EQ(corners.size(), reference.tangents.size());
  for (std::size_t c = 0; c < corners.size(); ++c) {
    const glm::vec4 want = reference.tangents[c], got = corners[c];
    for (int i = 0; i < 3; ++i)
      ASSERT_NEAR(got[i], want[i], 1e-4)
          << reference.name << " (" << how << ") corner " << c << " component " << i;
    ASSERT_EQ(got.w, want.w) << reference.name << " (" << how << ") corner " << c << " sign";
  }
}

inline ReferenceMesh reference_mesh(const std::string& name) {
  for (ReferenceMesh& mesh : reference_meshes())
    if (mesh.name == name) return mesh;
  ADD_FAILURE() << "no reference mesh " << name;
  return {};
}

}  // namespace skinray::test
