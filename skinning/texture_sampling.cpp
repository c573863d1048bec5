#include "skinning/texture_sampling.h"

#include "skinning/normal_map.h"
#include "skinning/posing.h"

namespace skinray {

const Texture* part_normal_map(const PreparedCharacter& prepared, std::size_t p) {
  const Character& character = *prepared.character;
  const Part& part = character.parts[p];
  const PreparedMesh& mesh = prepared.parts[p];
  if (mesh.flat_shaded || mesh.vertex_count == 0 || mesh.tangent_w.size() != mesh.vertex_count)
    return nullptr;
  if (part.material < 0 || part.material >= int(character.materials.size())) return nullptr;
  const int t = character.materials[part.material].normal_texture;
  if (t < 0 || t >= int(character.textures.size()) ||
      part.mesh.normal_map_texcoords().size() != mesh.vertex_count)
    return nullptr;
  const Texture& texture = character.textures[t];
  return has_pixels(texture) && texture.channels >= 3 ? &texture : nullptr;
}

std::vector<glm::vec3> vertex_normal_map_texels(const PreparedCharacter& prepared, std::size_t p) {
  const Texture* map = part_normal_map(prepared, p);
  if (!map) return {};
  const Part& part = prepared.character->parts[p];
  const float scale = prepared.character->materials[part.material].normal_scale;
  const std::vector<glm::vec2>& uvs = part.mesh.normal_map_texcoords();
  static const ByteToFloat linear(false);
  std::vector<glm::vec3> texels(uvs.size());
  for (std::size_t v = 0; v < uvs.size(); ++v)
    texels[v] = decode_normal_texel(sample_texture(*map, uvs[v], linear), scale);
  return texels;
}

}  // namespace skinray
