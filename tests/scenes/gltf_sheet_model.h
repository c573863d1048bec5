// A normal-mapped glTF character for the tangent tests: the reference MikkTSpace mesh
// `mirrored_sheet` (tests/reference/mikktspace_tangents.json), indexed, as one rigid
// primitive whose material has a normal texture.
#pragma once

#include <string>
#include <vector>

#include "tests/reference/mikktspace_reference.h"
#include "tests/scenes/gltf_test_file.h"

namespace skinray::test {

struct SheetSpec {
  bool normals = true;
  bool normal_map = true;
  int normal_texcoord = 0;      // the map's TEXCOORD_n
  bool write_texcoord = true;   // write that set (TEXCOORD_0 is always written)
  std::vector<float> tangents;  // TANGENT, 4 per vertex; empty: none
  bool texture_transform = false;
};

// The reference's mirrored sheet, indexed, as a rigid glTF primitive: its UVs in the map's
// set; TEXCOORD_0 holds other UVs when the map reads another set.
inline GltfFile sheet_model(const test::ReferenceMesh& reference, const SheetSpec& spec) {
  const RestMesh mesh = test::rest_mesh(reference, true);
  std::vector<float> positions, normals, uvs, other_uvs;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    for (int c = 0; c < 3; ++c) positions.push_back(mesh.positions[v][c]);
    for (int c = 0; c < 3; ++c) normals.push_back(mesh.normals[v][c]);
    for (int c = 0; c < 2; ++c) uvs.push_back(mesh.uvs[v][c]);
    other_uvs.push_back(mesh.positions[v].y), other_uvs.push_back(0.3f * mesh.positions[v].x);
  }
  std::vector<uint16_t> indices;
  for (const glm::uvec3& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) indices.push_back(static_cast<uint16_t>(t[k]));
  GltfFile file;
  nlohmann::json attributes;
  attributes["POSITION"] = file.add_data(positions, kFloat, "VEC3");
  if (spec.normals) attributes["NORMAL"] = file.add_data(normals, kFloat, "VEC3");
  if (spec.normal_texcoord == 0) {
    attributes["TEXCOORD_0"] = file.add_data(uvs, kFloat, "VEC2");
  } else {
    attributes["TEXCOORD_0"] = file.add_data(other_uvs, kFloat, "VEC2");
    if (spec.write_texcoord)
      attributes["TEXCOORD_" + std::to_string(spec.normal_texcoord)] =
          file.add_data(uvs, kFloat, "VEC2");
  }
  if (!spec.tangents.empty()) attributes["TANGENT"] = file.add_data(spec.tangents, kFloat, "VEC4");
  nlohmann::json primitive = {{"attributes", attributes},
                              {"indices", file.add_data(indices, kUnsignedShort, "SCALAR")},
                              {"material", 0}};
  nlohmann::json normal_texture = {
      {"index", 0}, {"texCoord", spec.normal_texcoord}, {"scale", 0.75}};
  if (spec.texture_transform)
    normal_texture["extensions"] = {{"KHR_texture_transform", {{"scale", {2, 2}}}}};
  nlohmann::json material = {{"name", "skin"}};
  if (spec.normal_map) material["normalTexture"] = normal_texture;
  const std::vector<uint8_t> bmp = test::tiny_bmp();
  file.doc["images"] = {{{"bufferView", file.add_view(bmp)}, {"mimeType", "image/bmp"}}};
  file.doc["textures"] = {{{"source", 0}}};
  file.doc["materials"] = {material};
  file.doc["meshes"] = {{{"name", "sheet"}, {"primitives", {primitive}}}};
  file.doc["nodes"] = {{{"name", "sheet"}, {"mesh", 0}}};
  file.doc["scenes"] = {{{"nodes", {0}}}};
  file.doc["scene"] = 0;
  if (spec.texture_transform) file.doc["extensionsUsed"] = {"KHR_texture_transform"};
  return file;
}

}  // namespace skinray::test
