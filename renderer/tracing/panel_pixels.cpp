#include "renderer/tracing/panel_pixels.h"

#include <algorithm>
#include <cstdint>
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
    out.kd = shading.diffuse, out.ks = shading.specular, out.s = shading.shininess;
    if (part.material >= 0 && part.material < int(character.materials.size())) {
      const Material& material = character.materials[part.material];
      out.color = glm::vec3(material.base_color_factor);
      // A decoded texture over TEXCOORD_0, or null.
      const auto texture = [&](int t) -> const Texture* {
        if (t < 0 || t >= int(character.textures.size()) ||
            part.mesh.uvs.size() != mesh.vertex_count || !has_pixels(character.textures[t]))
          return nullptr;
        return &character.textures[t];
      };
      out.texture = texture(material.base_color_texture);
      out.texture_transform = material.base_color_transform;
      // Parts without a material keep the uniform one in either model (a grey of our choosing
      // has no metallic or roughness to map).
      out.gltf = shading.material == MaterialModel::kGltf;
      if (out.gltf) {
        out.metallic = material.metallic_factor, out.roughness = material.roughness_factor;
        out.metallic_roughness = texture(material.metallic_roughness_texture);
        out.metallic_roughness_transform = material.metallic_roughness_transform;
      }
      if (out.texture || out.metallic_roughness) out.uvs = part.mesh.uvs.data();
    }
    if (!out.metallic_roughness) {
      const PhongSurface surface = part_surface(out, out.color, glm::vec2(0.0f));
      const glm::vec3 ks = surface.specular;
      out.specular_cutoff = specular_cutoff(std::max({ks.x, ks.y, ks.z}), surface.shininess);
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

ToneCurve shaded_tone_curve(std::span<const PartShading> parts, std::span<const Light> lights,
                            const ShadingSettings& shading) {
  float brightest = 0.0f;
  for (const PartShading& part : parts) {
    // Textures only darken: colours and roughness are their factors times texels <= 1.
    const float color_max = std::max({part.color.x, part.color.y, part.color.z, 0.0f});
    float roughness = part.roughness;
    if (part.metallic_roughness) {
      // The least roughness texel (G; the one channel of a grey texture), as sample_texture
      // reads it: bilinear weights only mix texels.
      const Texture& t = *part.metallic_roughness;
      const std::size_t g = t.channels >= 3 ? 1 : 0;
      uint8_t least = 255;
      for (std::size_t i = g; i < t.pixels.size(); i += std::size_t(t.channels))
        least = std::min(least, t.pixels[i]);
      roughness *= float(least) / 255.0f;
    }
    // The largest ks' over the part: the smoothest exponent's, unmixed (metallic 0) or fully
    // tinted (metallic 1, by a colour up to color_max).
    PartShading smoothest = part;
    smoothest.metallic = 0.0f, smoothest.roughness = roughness;
    smoothest.metallic_roughness = nullptr;
    const PhongSurface surface = part_surface(smoothest, part.color, glm::vec2(0.0f));
    const float specular_max = surface.specular.x * std::max(1.0f, color_max);
    brightest = std::max(brightest, brightest_phong_radiance(lights, shading.ambient, color_max,
                                                             part.kd, specular_max));
  }
  return make_tone_curve(shading.tone, shading.exposure, brightest);
}

}  // namespace skinray
