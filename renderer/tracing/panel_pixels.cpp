#include "renderer/tracing/panel_pixels.h"

#include <stdexcept>
#include <string>

namespace skinray {

std::vector<PartShading> part_shading(const RayScene& scene, const PosedCharacter& posed,
                                      NormalMethod method, const ShadingSettings& shading) {
  const PreparedCharacter& prepared = scene.prepared();
  const Character& character = *prepared.character;
  std::vector<PartShading> parts(prepared.parts.size());
  const int m = method_index(method);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    PartShading& out = parts[p];
    const PreparedMesh& mesh = prepared.parts[p];
    out.triangles = mesh.triangles.data();
    const Vec3Soa& normals = posed.parts[p].normals[m];
    if (mesh.vertex_count > 0 && normals.size() != mesh.vertex_count)
      throw std::invalid_argument("shading: the posed character has no '" +
                                  std::string(method_name(method)) + "' normals for part " +
                                  std::to_string(p));
    out.nx = normals.x.data(), out.ny = normals.y.data(), out.nz = normals.z.data();
    const Part& part = character.parts[p];
    out.color = shading.default_color;
    if (part.material >= 0 && part.material < int(character.materials.size())) {
      const Material& material = character.materials[part.material];
      out.color = glm::vec3(material.base_color_factor);
      const int t = material.base_color_texture;
      if (t >= 0 && t < int(character.textures.size()) &&
          part.mesh.uvs.size() == mesh.vertex_count) {
        const Texture& texture = character.textures[t];
        if (has_pixels(texture)) {
          out.texture = &texture;
          out.uvs = part.mesh.uvs.data();
        }
      }
    }
    const Texture* normal_map = shading.normal_maps ? part_normal_map(prepared, p) : nullptr;
    // The limit reference has no tangent frame: it shades unmapped.
    if (normal_map && method != NormalMethod::kLimit) {
      const Vec3Soa& tangents = posed.parts[p].tangents[m];
      if (tangents.size() != mesh.vertex_count)
        throw std::invalid_argument("shading: the posed character has no '" +
                                    std::string(method_name(method)) +
                                    "' tangents for the normal map of part " + std::to_string(p));
      const Material& material = character.materials[part.material];
      out.normal_map = normal_map;
      out.normal_uvs = part.mesh.normal_map_texcoords().data();
      out.normal_scale = material.normal_scale;
      out.handedness = mesh.tangent_w.data();
      out.tx = tangents.x.data(), out.ty = tangents.y.data(), out.tz = tangents.z.data();
      if (method == NormalMethod::kExact &&
          shading.normal_map_transform == NormalMapTransform::kExact &&
          posed.parts[p].has_exact_cofactor())
        out.cofactor = posed.parts[p].exact_cofactor.data();
    }
  }
  return parts;
}

}  // namespace skinray
