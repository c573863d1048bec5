#include "scenes/gltf_materials.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

// Debian's libstb provides the implementation (libtinygltf links the same library).
#include <stb_image.h>

namespace skinray::gltf {

namespace {

// Extensions whose `source` names an image in a format the extension defines; the texture's
// own `source` is then the core (PNG/JPEG) fallback for viewers without it.
constexpr const char* kImageExtensions[] = {"EXT_texture_webp", "KHR_texture_basisu",
                                            "MSFT_texture_dds"};

std::string label(const char* kind, std::size_t index, const std::string& name) {
  return std::string(kind) + " " + std::to_string(index) + (name.empty() ? "" : " '" + name + "'");
}

// The images a texture may use, best first: the core source, then the extensions' sources.
std::vector<int> texture_sources(const tinygltf::Texture& texture) {
  std::vector<int> sources;
  if (texture.source >= 0) sources.push_back(texture.source);
  for (const char* extension : kImageExtensions) {
    const auto it = texture.extensions.find(extension);
    if (it == texture.extensions.end() || !it->second.IsObject()) continue;
    const tinygltf::Value& source = it->second.Get("source");
    if (source.IsNumber() && source.GetNumberAsInt() >= 0)
      sources.push_back(source.GetNumberAsInt());
  }
  return sources;
}

class TextureDecoder {
 public:
  TextureDecoder(const std::vector<ImageSource>& images, const AccessorReader& reader,
                 InputBudget& budget, Character* character, bool decode_pixels)
      : images_(images),
        reader_(reader),
        budget_(budget),
        character_(*character),
        decode_pixels_(decode_pixels),
        slots_(images.size()) {}

  // The Character texture of image `index`, or -1 with *why set.
  int texture(int index, std::string* why) {
    if (index < 0 || index >= static_cast<int>(images_.size())) {
      *why = "image " + std::to_string(index) + " does not exist";
      return -1;
    }
    Slot& slot = slots_[index];
    if (!slot.tried) {
      slot.tried = true;
      Texture texture;
      slot.why = decode(index, &texture);
      if (slot.why.empty()) {
        slot.texture = static_cast<int>(character_.textures.size());
        character_.textures.push_back(std::move(texture));
      }
    }
    *why = slot.why;
    return slot.texture;
  }

 private:
  struct Slot {
    bool tried = false;
    int texture = -1;
    std::string why;  // why it could not be decoded
  };

  // Returns "" with *out filled, or why the image could not be decoded.
  std::string decode(int index, Texture* out) {
    const ImageSource& image = images_[index];
    const std::string name = label("image", index, image.name) +
                             (image.mime_type.empty() ? "" : " (" + image.mime_type + ")");
    std::vector<uint8_t> owned;
    const unsigned char* bytes = nullptr;
    std::size_t size = 0;
    if (image.buffer_view >= 0) {
      const AccessorReader::Range range = reader_.view_range(image.buffer_view, name);
      bytes = range.bytes, size = range.length;
    } else if (!image.data_uri.empty()) {
      try {
        owned = decode_data_uri(image.data_uri).bytes;
      } catch (const std::invalid_argument& e) {
        return name + ": invalid data URI: " + e.what();
      }
    } else if (!image.file.empty()) {
      try {
        owned = read_regular_file(image.file);
      } catch (const InputError& e) {
        return name + ": " + e.what();
      }
    } else {
      return name + " has neither a uri nor a bufferView";
    }
    if (!bytes) bytes = owned.data(), size = owned.size();
    int width = 0, height = 0, channels = 0;
    if (size > INT_MAX ||
        !stbi_info_from_memory(bytes, static_cast<int>(size), &width, &height, &channels))
      return name + ": " + stbi_failure_reason();
    // RGBA, as tinygltf's loader gave it; the pixels count as decoded data.
    const std::size_t samples = std::size_t(width) * height * 4;
    budget_.charge(samples, true, name + " decoded");
    out->width = width;
    out->height = height;
    out->channels = 4;
    if (!decode_pixels_) return "";
    out->pixels.resize(samples);
    // The decoders report the size again: it must be the one charged and allocated.
    auto same_size = [&] { return std::size_t(width) * height * 4 == samples; };
    if (stbi_is_16_bit_from_memory(bytes, static_cast<int>(size))) {
      // 16-bit PNGs: rounded to 8 bits as before (stb's own conversion truncates).
      stbi_us* pixels =
          stbi_load_16_from_memory(bytes, static_cast<int>(size), &width, &height, &channels, 4);
      if (!pixels || !same_size()) {
        stbi_image_free(pixels);
        return name + ": " + (pixels ? "inconsistent size" : stbi_failure_reason());
      }
      for (std::size_t i = 0; i < samples; ++i)
        out->pixels[i] = static_cast<uint8_t>((pixels[i] + 128) / 257);
      stbi_image_free(pixels);
    } else {
      stbi_uc* pixels =
          stbi_load_from_memory(bytes, static_cast<int>(size), &width, &height, &channels, 4);
      if (!pixels || !same_size()) {
        stbi_image_free(pixels);
        return name + ": " + (pixels ? "inconsistent size" : stbi_failure_reason());
      }
      std::memcpy(out->pixels.data(), pixels, samples);
      stbi_image_free(pixels);
    }
    return "";
  }

  const std::vector<ImageSource>& images_;
  const AccessorReader& reader_;
  InputBudget& budget_;
  Character& character_;
  bool decode_pixels_;
  std::vector<Slot> slots_;
};

// A finite double that stays finite as a float (1e39 does not).
bool float_finite(double value) {
  return std::isfinite(value) && std::abs(value) <= double(std::numeric_limits<float>::max());
}

bool all_float_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), float_finite);
}

// A texture reference's coordinates: the TEXCOORD_n it reads and its KHR_texture_transform
// (whose own texCoord overrides the reference's). A malformed transform is ignored with a note.
struct TextureCoordinates {
  int texcoord = 0;
  UvTransform transform;
};

TextureCoordinates texture_coordinates(const tinygltf::ExtensionMap& extensions, int texcoord,
                                       const std::string& what, std::vector<std::string>& notes) {
  TextureCoordinates out{.texcoord = texcoord};
  const auto it = extensions.find("KHR_texture_transform");
  if (it == extensions.end()) return out;
  const tinygltf::Value& ext = it->second;
  bool ok = ext.IsObject();
  // A pair of finite numbers, or absent (the default stays).
  const auto pair = [&](const char* key, glm::vec2& value) {
    if (!ok || !ext.Has(key)) return;
    const tinygltf::Value& v = ext.Get(key);
    ok = v.IsArray() && v.ArrayLen() == 2 && v.Get(0).IsNumber() && v.Get(1).IsNumber() &&
         float_finite(v.Get(0).GetNumberAsDouble()) && float_finite(v.Get(1).GetNumberAsDouble());
    if (ok) value = glm::vec2(v.Get(0).GetNumberAsDouble(), v.Get(1).GetNumberAsDouble());
  };
  pair("offset", out.transform.offset);
  pair("scale", out.transform.scale);
  if (ok && ext.Has("rotation")) {
    const tinygltf::Value& r = ext.Get("rotation");
    ok = r.IsNumber() && float_finite(r.GetNumberAsDouble());
    if (ok) out.transform.rotation = float(r.GetNumberAsDouble());
  }
  if (ok && ext.Has("texCoord")) {
    const tinygltf::Value& t = ext.Get("texCoord");
    ok = t.IsInt() && t.GetNumberAsInt() >= 0;
    if (ok) out.texcoord = t.GetNumberAsInt();
  }
  if (!ok) {
    notes.push_back("warning: " + what +
                    ": malformed KHR_texture_transform (offset and scale [x, y], rotation and "
                    "texCoord numbers): read untransformed");
    return {.texcoord = texcoord};
  }
  return out;
}

}  // namespace

void read_materials(const tinygltf::Model& model, const std::vector<ImageSource>& images,
                    const GltfLoadOptions& options, const AccessorReader& reader,
                    InputBudget& budget, Character* character) {
  const bool load_textures = options.load_textures;
  const bool load_base_color = load_textures && options.load_base_color_textures;
  TextureDecoder decoder(images, reader, budget, character, options.decode_texture_pixels);
  for (std::size_t m = 0; m < model.materials.size(); ++m) {
    const tinygltf::Material& in = model.materials[m];
    Material out;
    out.name = in.name;
    const auto& factor = in.pbrMetallicRoughness.baseColorFactor;
    if (factor.size() == 4 && all_float_finite(factor))
      out.base_color_factor = glm::vec4(factor[0], factor[1], factor[2], factor[3]);
    const tinygltf::PbrMetallicRoughness& pbr = in.pbrMetallicRoughness;
    // Out of [0, 1] the factors mean nothing (the specification's range): clamped.
    if (float_finite(pbr.metallicFactor))
      out.metallic_factor = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
    if (float_finite(pbr.roughnessFactor))
      out.roughness_factor = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
    const std::string material = "material " + std::to_string(m);
    // The Character texture of glTF texture `index` (-1 with a warning when it has no image or
    // none decodes; `fallback` says what is used instead).
    auto load_texture = [&](int index, const std::string& what, const std::string& fallback) {
      const std::vector<int> sources = index < static_cast<int>(model.textures.size())
                                           ? texture_sources(model.textures[index])
                                           : std::vector<int>{};
      if (sources.empty()) {
        character->notes.push_back("warning: " + material + ": " + what + " " +
                                   std::to_string(index) + " has no image: ignored");
        return -1;
      }
      std::string reasons;
      for (int source : sources) {
        std::string why;
        const int texture = decoder.texture(source, &why);
        if (texture >= 0) return texture;
        reasons += (reasons.empty() ? "" : "; ") + why;
      }
      character->notes.push_back("warning: " + material + ": " + what + " " +
                                 std::to_string(index) + " could not be decoded (" + reasons +
                                 "): " + fallback);
      return -1;
    };
    // The textures read over TEXCOORD_0, like the base colour (-1 when absent or unusable).
    auto load_texcoord0_texture = [&](const tinygltf::TextureInfo& info, const std::string& what,
                                      const std::string& fallback, UvTransform* transform) {
      if (info.index < 0) return -1;
      const TextureCoordinates coordinates = texture_coordinates(
          info.extensions, info.texCoord, material + ": " + what, character->notes);
      if (coordinates.texcoord != 0) {
        character->notes.push_back("warning: " + material + ": " + what + " uses TEXCOORD_" +
                                   std::to_string(coordinates.texcoord) +
                                   " (only TEXCOORD_0 is read): texture ignored");
        return -1;
      }
      *transform = coordinates.transform;
      return load_texture(info.index, what, fallback);
    };
    if (load_base_color)
      out.base_color_texture =
          load_texcoord0_texture(pbr.baseColorTexture, "base color texture",
                                 "base colour factor used", &out.base_color_transform);
    if (load_base_color && options.load_metallic_roughness_textures)
      out.metallic_roughness_texture =
          load_texcoord0_texture(pbr.metallicRoughnessTexture, "metallic-roughness texture",
                                 "its factors used", &out.metallic_roughness_transform);
    const tinygltf::NormalTextureInfo& normal = in.normalTexture;
    if (normal.index >= 0) {
      const bool has_image = normal.index < static_cast<int>(model.textures.size()) &&
                             !texture_sources(model.textures[normal.index]).empty();
      const TextureCoordinates coordinates = texture_coordinates(
          normal.extensions, normal.texCoord, material + ": normal texture", character->notes);
      if (coordinates.texcoord < 0 || coordinates.texcoord > kMaxNormalMapTexcoord) {
        character->notes.push_back("warning: " + material + ": normal texture reads TEXCOORD_" +
                                   std::to_string(coordinates.texcoord) + " (at most TEXCOORD_" +
                                   std::to_string(kMaxNormalMapTexcoord) +
                                   " is read): no normal map");
      } else if (!float_finite(normal.scale)) {
        character->notes.push_back("warning: " + material +
                                   ": normal texture scale is not finite: no normal map");
      } else if (!has_image) {
        character->notes.push_back("warning: " + material + ": normal texture " +
                                   std::to_string(normal.index) + " has no image: no normal map");
      } else {
        out.normal_texcoord = coordinates.texcoord;
        out.normal_transform = coordinates.transform;
        out.normal_scale = static_cast<float>(normal.scale);
        if (load_textures)
          out.normal_texture =
              load_texture(normal.index, "normal texture", "no normal map shading");
      }
    }
    character->materials.push_back(std::move(out));
  }
}

}  // namespace skinray::gltf
