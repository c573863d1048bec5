#include "scenes/gltf_loader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <tiny_gltf.h>

namespace skinray {

namespace {

// Extensions whose content the loader handles in full.
constexpr const char* kSupportedExtensions[] = {
    "KHR_mesh_quantization",  // any component type for attributes: the accessor reader handles it
};

std::string join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

std::string trim(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  return text.substr(first);
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);)
    if (!trim(line).empty()) lines.push_back(trim(line));
  return lines;
}

std::vector<unsigned char> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the file");
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

uint32_t read_u32_le(const unsigned char* bytes) {
  return uint32_t(bytes[0]) | uint32_t(bytes[1]) << 8 | uint32_t(bytes[2]) << 16 |
         uint32_t(bytes[3]) << 24;
}

// The GLB container's own sizes, checked before tinygltf sees it, so that a truncated file
// gets a message that says so.
void check_glb_container(const std::string& file, const std::vector<unsigned char>& bytes) {
  if (bytes.size() < 20)
    throw InputError(file + ": truncated .glb: " + std::to_string(bytes.size()) +
                     " bytes, less than the 12-byte header and a chunk header");
  const uint32_t version = read_u32_le(bytes.data() + 4);
  if (version != 2)
    throw InputError(file + ": .glb container version " + std::to_string(version) +
                     " (only glTF 2.0 is supported)");
  const uint32_t length = read_u32_le(bytes.data() + 8);
  if (length > bytes.size())
    throw InputError(file + ": truncated .glb: the header says " + std::to_string(length) +
                     " bytes, the file has " + std::to_string(bytes.size()));
  const uint64_t json_length = read_u32_le(bytes.data() + 12);
  const uint32_t json_type = read_u32_le(bytes.data() + 16);
  if (json_type != 0x4E4F534Au) throw InputError(file + ": .glb: the first chunk is not JSON");
  if (20 + json_length > length)
    throw InputError(file + ": truncated .glb: the JSON chunk (" + std::to_string(json_length) +
                     " bytes) runs past the end of the file");
  const uint64_t bin_header = 20 + json_length;
  if (bin_header + 8 <= length) {
    const uint64_t bin_length = read_u32_le(bytes.data() + bin_header);
    if (bin_header + 8 + bin_length > length)
      throw InputError(file + ": truncated .glb: the BIN chunk (" + std::to_string(bin_length) +
                       " bytes) runs past the end of the file");
  }
}

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// Reads glTF accessors into plain numbers, checking every byte range against the bufferView
// and buffer sizes (the file is untrusted input).
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, std::string file)
      : model_(model), file_(std::move(file)) {}

  struct Data {
    std::size_t count = 0;
    int components = 0;
    std::vector<double> values;  // count * components, normalized integers already in [0,1]
    double at(std::size_t element, int component) const {
      return values[element * components + component];
    }
  };

  // `what` names the use ("mesh 'Body' primitive 0 POSITION") for error messages.
  // `types` lists the allowed TINYGLTF_TYPE_*; `component_types` the allowed component types
  // (empty: any).
  Data read(int index, const std::string& what, std::initializer_list<int> types,
            std::initializer_list<int> component_types = {}) const {
    if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
      fail(what + ": accessor " + std::to_string(index) + " does not exist (the file has " +
           std::to_string(model_.accessors.size()) + ")");
    const tinygltf::Accessor& accessor = model_.accessors[index];
    const std::string name = what + " (accessor " + std::to_string(index) + ")";
    if (std::find(types.begin(), types.end(), accessor.type) == types.end())
      fail(name + ": unexpected type " + type_name(accessor.type));
    if (component_types.size() && std::find(component_types.begin(), component_types.end(),
                                            accessor.componentType) == component_types.end())
      fail(name + ": component type " + std::to_string(accessor.componentType) +
           " is not allowed here");
    const int component_size = tinygltf::GetComponentSizeInBytes(accessor.componentType);
    const int components = tinygltf::GetNumComponentsInType(accessor.type);
    if (component_size <= 0 || components <= 0) fail(name + ": invalid component type or type");
    if (accessor.count > (std::size_t{1} << 31)) fail(name + ": count is unreasonably large");

    Data data;
    data.count = accessor.count;
    data.components = components;
    const std::size_t element_size = std::size_t(component_size) * components;
    // Sizes are checked before the allocation: a malformed count must be an error, not bad_alloc.
    Range range;
    std::size_t stride = element_size;
    if (accessor.bufferView >= 0) {
      range = view_range(accessor.bufferView, name);
      stride = range.stride ? range.stride : element_size;
      if (stride < element_size)
        fail(name + ": byteStride " + std::to_string(stride) + " is smaller than an element (" +
             std::to_string(element_size) + " bytes)");
      check_fits(range, accessor.byteOffset, stride, accessor.count, element_size, name);
    } else if (accessor.count > kMaxZeroFilledElements) {
      fail(name + ": count " + std::to_string(accessor.count) +
           " without a bufferView is unreasonably large");
    }
    data.values.assign(accessor.count * components, 0.0);  // no bufferView: zeros (glTF)
    if (accessor.bufferView >= 0) {
      for (std::size_t e = 0; e < accessor.count; ++e)
        decode(range.bytes + accessor.byteOffset + e * stride, accessor.componentType, components,
               accessor.normalized, &data.values[e * components]);
    }
    if (accessor.sparse.isSparse) apply_sparse(accessor, name, element_size, &data);
    for (double v : data.values)
      if (!std::isfinite(v)) fail(name + ": contains NaN or infinite values");
    return data;
  }

 private:
  // An accessor with no bufferView is all zeros (plus its sparse values): nothing in the file
  // bounds its size, so this does (16M elements, more than any real primitive has).
  static constexpr std::size_t kMaxZeroFilledElements = std::size_t{1} << 24;

  struct Range {
    const unsigned char* bytes = nullptr;  // start of the bufferView
    std::size_t length = 0;
    std::size_t stride = 0;  // 0: tightly packed
  };

  [[noreturn]] void fail(const std::string& what) const { throw InputError(file_ + ": " + what); }

  static std::string type_name(int type) {
    switch (type) {
      case TINYGLTF_TYPE_SCALAR:
        return "SCALAR";
      case TINYGLTF_TYPE_VEC2:
        return "VEC2";
      case TINYGLTF_TYPE_VEC3:
        return "VEC3";
      case TINYGLTF_TYPE_VEC4:
        return "VEC4";
      case TINYGLTF_TYPE_MAT2:
        return "MAT2";
      case TINYGLTF_TYPE_MAT3:
        return "MAT3";
      case TINYGLTF_TYPE_MAT4:
        return "MAT4";
    }
    return std::to_string(type);
  }

  Range view_range(int view_index, const std::string& name) const {
    if (view_index < 0 || view_index >= static_cast<int>(model_.bufferViews.size()))
      fail(name + ": bufferView " + std::to_string(view_index) + " does not exist");
    const tinygltf::BufferView& view = model_.bufferViews[view_index];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
      fail(name + ": bufferView " + std::to_string(view_index) + " names buffer " +
           std::to_string(view.buffer) + ", which does not exist");
    const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
    if (view.byteOffset > buffer.data.size() ||
        view.byteLength > buffer.data.size() - view.byteOffset)
      fail(name + ": bufferView " + std::to_string(view_index) + " (bytes " +
           std::to_string(view.byteOffset) + ".." +
           std::to_string(view.byteOffset + view.byteLength) + ") runs past the end of buffer " +
           std::to_string(view.buffer) + " (" + std::to_string(buffer.data.size()) + " bytes)");
    return {buffer.data.data() + view.byteOffset, view.byteLength, view.byteStride};
  }

  // Elements at offset + i * stride, i < count, each element_size bytes, lie inside the range.
  void check_fits(const Range& range, std::size_t offset, std::size_t stride, std::size_t count,
                  std::size_t element_size, const std::string& name) const {
    if (count == 0) return;
    const bool fits = offset <= range.length && element_size <= range.length - offset &&
                      (count - 1) <= (range.length - offset - element_size) / stride;
    if (!fits)
      fail(name + ": buffer too short: " + std::to_string(count) + " elements of " +
           std::to_string(element_size) + " bytes (stride " + std::to_string(stride) + ", offset " +
           std::to_string(offset) + ") need " +
           std::to_string(offset + (count - 1) * stride + element_size) +
           " bytes, the bufferView has " + std::to_string(range.length));
  }

  template <typename T>
  static T load(const unsigned char* bytes) {
    T value;
    std::memcpy(&value, bytes, sizeof(T));  // unaligned-safe
    return value;
  }

  static void decode(const unsigned char* bytes, int component_type, int components,
                     bool normalized, double* out) {
    for (int c = 0; c < components; ++c) {
      double v = 0.0;
      switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
          const double raw = load<int8_t>(bytes + c);
          v = normalized ? std::max(raw / 127.0, -1.0) : raw;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
          const double raw = load<uint8_t>(bytes + c);
          v = normalized ? raw / 255.0 : raw;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          const double raw = load<int16_t>(bytes + 2 * c);
          v = normalized ? std::max(raw / 32767.0, -1.0) : raw;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          const double raw = load<uint16_t>(bytes + 2 * c);
          v = normalized ? raw / 65535.0 : raw;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_INT:
          v = load<int32_t>(bytes + 4 * c);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
          v = load<uint32_t>(bytes + 4 * c);
          break;
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          v = load<float>(bytes + 4 * c);
          break;
        case TINYGLTF_COMPONENT_TYPE_DOUBLE:
          v = load<double>(bytes + 8 * c);
          break;
      }
      out[c] = v;
    }
  }

  void apply_sparse(const tinygltf::Accessor& accessor, const std::string& name,
                    std::size_t element_size, Data* data) const {
    const auto& sparse = accessor.sparse;
    const std::string sparse_name = name + " sparse";
    if (sparse.count < 0 || static_cast<std::size_t>(sparse.count) > accessor.count)
      fail(sparse_name + ": count " + std::to_string(sparse.count) + " exceeds the accessor's " +
           std::to_string(accessor.count));
    const std::size_t count = static_cast<std::size_t>(sparse.count);
    const int index_type = sparse.indices.componentType;
    const int index_size = tinygltf::GetComponentSizeInBytes(index_type);
    if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(sparse_name + ": indices component type " + std::to_string(index_type) +
           " is not an unsigned integer type");
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
      fail(sparse_name + ": negative byteOffset");
    const Range indices = view_range(sparse.indices.bufferView, sparse_name + " indices");
    check_fits(indices, sparse.indices.byteOffset, index_size, count, index_size,
               sparse_name + " indices");
    const Range values = view_range(sparse.values.bufferView, sparse_name + " values");
    check_fits(values, sparse.values.byteOffset, element_size, count, element_size,
               sparse_name + " values");
    for (std::size_t i = 0; i < count; ++i) {
      double target = 0.0;
      decode(indices.bytes + sparse.indices.byteOffset + i * index_size, index_type, 1, false,
             &target);
      if (target >= static_cast<double>(accessor.count))
        fail(sparse_name + ": index " + std::to_string(static_cast<uint64_t>(target)) +
             " is out of range (count " + std::to_string(accessor.count) + ")");
      decode(values.bytes + sparse.values.byteOffset + i * element_size, accessor.componentType,
             data->components, accessor.normalized,
             &data->values[static_cast<std::size_t>(target) * data->components]);
    }
  }

  const tinygltf::Model& model_;
  std::string file_;
};

class CharacterBuilder {
 public:
  CharacterBuilder(const tinygltf::Model& model, const std::filesystem::path& path,
                   const GltfLoadOptions& options)
      : model_(model), file_(path.string()), options_(options), reader_(model, file_) {
    character_.name = path.stem().string();
    character_.source = file_;
  }

  Character build() {
    note_extensions();
    read_nodes();
    read_skins();
    read_materials();
    traverse_scene();
    read_animations();
    if (!morph_meshes_.empty())
      warn("morph targets ignored (rest shape used): " + join(morph_meshes_));
    if (!morph_animations_.empty())
      warn("morph target animation ignored in " + std::to_string(morph_animations_.size()) +
           " animation" + (morph_animations_.size() > 1 ? "s: " : ": ") + join(morph_animations_));
    return std::move(character_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(file_ + ": " + what); }
  void warn(const std::string& what) { character_.notes.push_back("warning: " + what); }
  void note(const std::string& what) { character_.notes.push_back(what); }

  std::string mesh_label(int mesh) const {
    const std::string& name = model_.meshes[mesh].name;
    return "mesh " + std::to_string(mesh) + (name.empty() ? "" : " '" + name + "'");
  }

  void note_extensions() {
    std::vector<std::string> ignored, required;
    for (const std::string& extension : model_.extensionsUsed) {
      const bool supported =
          std::any_of(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                      [&](const char* s) { return extension == s; });
      if (supported) continue;
      const bool is_required =
          std::find(model_.extensionsRequired.begin(), model_.extensionsRequired.end(),
                    extension) != model_.extensionsRequired.end();
      (is_required ? required : ignored).push_back(extension);
    }
    for (const std::string& extension : model_.extensionsRequired)
      if (std::find(model_.extensionsUsed.begin(), model_.extensionsUsed.end(), extension) ==
              model_.extensionsUsed.end() &&
          std::none_of(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                       [&](const char* s) { return extension == s; }))
        required.push_back(extension);
    if (!required.empty())
      warn("required extensions not supported, loading what is supported: " + join(required));
    if (!ignored.empty()) warn("unsupported extensions ignored: " + join(ignored));
  }

  void read_nodes() {
    const int count = static_cast<int>(model_.nodes.size());
    character_.nodes.resize(count);
    for (int i = 0; i < count; ++i) {
      const tinygltf::Node& in = model_.nodes[i];
      Node& out = character_.nodes[i];
      out.name = in.name;
      const std::string label = "node " + std::to_string(i);
      if (!all_finite(in.translation) || !all_finite(in.rotation) || !all_finite(in.scale) ||
          !all_finite(in.matrix))
        fail(label + ": NaN or infinite transform");
      if (in.matrix.size() == 16) {
        glm::dmat4 m;
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) m[c][r] = in.matrix[c * 4 + r];
        out.rest.matrix = m;
      } else if (!in.matrix.empty()) {
        fail(label + ": matrix has " + std::to_string(in.matrix.size()) + " numbers, not 16");
      }
      if (in.translation.size() == 3)
        out.rest.translation = {in.translation[0], in.translation[1], in.translation[2]};
      if (in.rotation.size() == 4) {
        out.rest.rotation =
            glm::dquat(in.rotation[3], in.rotation[0], in.rotation[1], in.rotation[2]);
        if (glm::length(out.rest.rotation) < 1e-12) fail(label + ": zero rotation quaternion");
        out.rest.rotation = glm::normalize(out.rest.rotation);
      }
      if (in.scale.size() == 3) out.rest.scale = {in.scale[0], in.scale[1], in.scale[2]};
      for (int child : in.children) {
        if (child < 0 || child >= count)
          fail(label + ": child " + std::to_string(child) + " does not exist");
        if (child == i) fail(label + " is its own child");
        if (character_.nodes[child].parent >= 0)
          fail("node " + std::to_string(child) + " has two parents (nodes " +
               std::to_string(character_.nodes[child].parent) + " and " + std::to_string(i) + ")");
        character_.nodes[child].parent = i;
      }
      if (in.mesh >= static_cast<int>(model_.meshes.size()))
        fail(label + ": mesh " + std::to_string(in.mesh) + " does not exist");
      if (in.skin >= static_cast<int>(model_.skins.size()))
        fail(label + ": skin " + std::to_string(in.skin) + " does not exist");
    }
    // A cycle through parents would make world matrices undefined.
    for (int i = 0; i < count; ++i) {
      int steps = 0;
      for (int n = character_.nodes[i].parent; n >= 0; n = character_.nodes[n].parent)
        if (++steps > count) fail("node " + std::to_string(i) + " is part of a cycle");
    }
  }

  void read_skins() {
    for (std::size_t s = 0; s < model_.skins.size(); ++s) {
      const tinygltf::Skin& in = model_.skins[s];
      const std::string label =
          "skin " + std::to_string(s) + (in.name.empty() ? "" : " '" + in.name + "'");
      if (in.joints.empty()) fail(label + " has no joints");
      if (in.joints.size() > std::numeric_limits<uint16_t>::max())
        fail(label + " has more than 65535 joints");
      Skin out;
      out.name = in.name;
      for (int joint : in.joints) {
        if (joint < 0 || joint >= static_cast<int>(model_.nodes.size()))
          fail(label + ": joint node " + std::to_string(joint) + " does not exist");
        out.joints.push_back(joint);
      }
      out.inverse_bind.assign(in.joints.size(), glm::dmat4(1.0));
      if (in.inverseBindMatrices >= 0) {
        const auto data = reader_.read(in.inverseBindMatrices, label + " inverseBindMatrices",
                                       {TINYGLTF_TYPE_MAT4}, {TINYGLTF_COMPONENT_TYPE_FLOAT});
        if (data.count < in.joints.size())
          fail(label + ": " + std::to_string(data.count) + " inverse bind matrices for " +
               std::to_string(in.joints.size()) + " joints");
        for (std::size_t j = 0; j < in.joints.size(); ++j)
          for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) out.inverse_bind[j][c][r] = data.at(j, c * 4 + r);
      }
      character_.skins.push_back(std::move(out));
    }
  }

  void read_materials() {
    std::vector<int> image_to_texture(model_.images.size(), -1);
    for (std::size_t m = 0; m < model_.materials.size(); ++m) {
      const tinygltf::Material& in = model_.materials[m];
      Material out;
      out.name = in.name;
      const auto& factor = in.pbrMetallicRoughness.baseColorFactor;
      if (factor.size() == 4 && all_finite(factor))
        out.base_color_factor = glm::vec4(factor[0], factor[1], factor[2], factor[3]);
      const tinygltf::TextureInfo& info = in.pbrMetallicRoughness.baseColorTexture;
      if (info.index >= 0 && options_.load_textures) {
        if (info.texCoord != 0)
          warn("material " + std::to_string(m) + ": base color texture uses TEXCOORD_" +
               std::to_string(info.texCoord) + " (only TEXCOORD_0 is read): texture ignored");
        else if (info.index < static_cast<int>(model_.textures.size()) &&
                 model_.textures[info.index].source >= 0 &&
                 model_.textures[info.index].source < static_cast<int>(model_.images.size()))
          out.base_color_texture =
              texture_for_image(model_.textures[info.index].source, &image_to_texture);
        else
          warn("material " + std::to_string(m) + ": base color texture " +
               std::to_string(info.index) + " has no image: ignored");
      }
      character_.materials.push_back(std::move(out));
    }
  }

  int texture_for_image(int image_index, std::vector<int>* image_to_texture) {
    int& slot = (*image_to_texture)[image_index];
    if (slot >= 0) return slot;
    const tinygltf::Image& image = model_.images[image_index];
    const std::string label = "image " + std::to_string(image_index) +
                              (image.name.empty() ? "" : " '" + image.name + "'");
    const int bytes_per_channel = image.bits == 16 ? 2 : 1;
    if (image.width <= 0 || image.height <= 0 || image.component <= 0 ||
        (image.bits != 8 && image.bits != 16) ||
        image.image.size() !=
            std::size_t(image.width) * image.height * image.component * bytes_per_channel) {
      warn(label + " could not be decoded: base color texture ignored");
      return -1;
    }
    Texture texture;
    texture.width = image.width;
    texture.height = image.height;
    texture.channels = image.component;
    const std::size_t samples = std::size_t(image.width) * image.height * image.component;
    texture.pixels.resize(samples);
    if (bytes_per_channel == 1) {
      std::memcpy(texture.pixels.data(), image.image.data(), samples);
    } else {
      for (std::size_t i = 0; i < samples; ++i) {
        uint16_t v;
        std::memcpy(&v, image.image.data() + 2 * i, 2);
        texture.pixels[i] = static_cast<uint8_t>((v + 128) / 257);
      }
    }
    slot = static_cast<int>(character_.textures.size());
    character_.textures.push_back(std::move(texture));
    return slot;
  }

  void traverse_scene() {
    std::vector<int> roots;
    if (!model_.scenes.empty()) {
      int scene = model_.defaultScene;
      if (scene >= static_cast<int>(model_.scenes.size()))
        fail("default scene " + std::to_string(scene) + " does not exist");
      if (scene < 0) scene = 0;
      roots = model_.scenes[scene].nodes;
    } else {
      for (std::size_t i = 0; i < character_.nodes.size(); ++i)
        if (character_.nodes[i].parent < 0) roots.push_back(static_cast<int>(i));
    }
    std::vector<bool> visited(character_.nodes.size(), false);
    std::vector<int> stack(roots.rbegin(), roots.rend());
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      if (n < 0 || n >= static_cast<int>(character_.nodes.size()))
        fail("scene root node " + std::to_string(n) + " does not exist");
      if (visited[n]) fail("node " + std::to_string(n) + " is reached twice in the scene");
      visited[n] = true;
      if (model_.nodes[n].mesh >= 0) add_mesh_instance(n);
      const auto& children = model_.nodes[n].children;
      stack.insert(stack.end(), children.rbegin(), children.rend());
    }
    // Count each glTF primitive once, however many nodes instance its mesh.
    std::set<std::pair<int, int>> primitives;
    std::size_t non_indexed = 0, no_normals = 0;
    for (std::size_t i = 0; i < character_.parts.size(); ++i) {
      const Part& part = character_.parts[i];
      if (!primitives.insert({part.source_mesh, part.source_primitive}).second) continue;
      non_indexed += unindexed_parts_.count(i);
      no_normals += part.mesh.normals.empty();
    }
    const std::string of_all = " of " + std::to_string(primitives.size()) + " primitives";
    if (non_indexed)
      note(std::to_string(non_indexed) + of_all +
           " not indexed: sequential triangles, coincident vertices welded at preparation");
    if (no_normals)
      note(std::to_string(no_normals) + of_all +
           " have no NORMAL: normals computed (area-weighted over the welded surface)");
    if (renormalized_vertices_)
      note(std::to_string(renormalized_vertices_) +
           " vertices have weights whose sum is off one by more than 0.01: normalized at "
           "preparation");
    if (square_normalized_vertices_)
      note(std::to_string(square_normalized_vertices_) +
           " of them have weights whose squares sum to one (a known exporter mistake)");
  }

  void add_mesh_instance(int node_index) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const tinygltf::Mesh& mesh = model_.meshes[node.mesh];
    bool has_targets = false;
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      const std::string label = mesh_label(node.mesh) + " primitive " + std::to_string(p);
      has_targets |= !primitive.targets.empty();
      if (primitive.mode != TINYGLTF_MODE_TRIANGLES) {
        warn(label + ": mode " + std::to_string(primitive.mode) + " (not triangles) ignored");
        continue;
      }
      Part part;
      part.name = mesh.name.empty() ? "mesh" + std::to_string(node.mesh) : mesh.name;
      if (mesh.primitives.size() > 1) part.name.append(1, '/').append(std::to_string(p));
      part.node = node_index;
      part.source_mesh = node.mesh;
      part.source_primitive = static_cast<int>(p);
      if (primitive.material >= static_cast<int>(model_.materials.size()))
        fail(label + ": material " + std::to_string(primitive.material) + " does not exist");
      part.material = primitive.material;
      const bool indexed = read_primitive(primitive, node.skin, label, &part);
      if (!indexed) unindexed_parts_.insert(character_.parts.size());
      character_.parts.push_back(std::move(part));
    }
    if (has_targets && std::find(morph_meshes_.begin(), morph_meshes_.end(),
                                 mesh_label(node.mesh)) == morph_meshes_.end())
      morph_meshes_.push_back(mesh_label(node.mesh));
  }

  int attribute(const tinygltf::Primitive& primitive, const char* name) const {
    const auto it = primitive.attributes.find(name);
    return it == primitive.attributes.end() ? -1 : it->second;
  }

  // Fills part->mesh (and part->skin); returns whether the primitive was indexed.
  bool read_primitive(const tinygltf::Primitive& primitive, int skin, const std::string& label,
                      Part* part) {
    RestMesh& mesh = part->mesh;
    const int position_accessor = attribute(primitive, "POSITION");
    if (position_accessor < 0) fail(label + ": no POSITION attribute");
    const auto positions =
        reader_.read(position_accessor, label + " POSITION", {TINYGLTF_TYPE_VEC3});
    const std::size_t vertex_count = positions.count;
    if (vertex_count > std::numeric_limits<uint32_t>::max()) fail(label + ": too many vertices");
    mesh.positions.resize(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v)
      mesh.positions[v] = glm::vec3(positions.at(v, 0), positions.at(v, 1), positions.at(v, 2));
    auto check_count = [&](const AccessorReader::Data& data, const std::string& what) {
      if (data.count != vertex_count)
        fail(label + " " + what + ": " + std::to_string(data.count) + " elements for " +
             std::to_string(vertex_count) + " vertices");
    };
    if (const int a = attribute(primitive, "NORMAL"); a >= 0) {
      const auto normals = reader_.read(a, label + " NORMAL", {TINYGLTF_TYPE_VEC3});
      check_count(normals, "NORMAL");
      mesh.normals.resize(vertex_count);
      for (std::size_t v = 0; v < vertex_count; ++v)
        mesh.normals[v] = glm::vec3(normals.at(v, 0), normals.at(v, 1), normals.at(v, 2));
    }
    if (const int a = attribute(primitive, "TEXCOORD_0"); a >= 0) {
      const auto uvs = reader_.read(a, label + " TEXCOORD_0", {TINYGLTF_TYPE_VEC2});
      check_count(uvs, "TEXCOORD_0");
      mesh.uvs.resize(vertex_count);
      for (std::size_t v = 0; v < vertex_count; ++v)
        mesh.uvs[v] = glm::vec2(uvs.at(v, 0), uvs.at(v, 1));
    }

    bool indexed = primitive.indices >= 0;
    std::vector<uint32_t> indices;
    if (indexed) {
      const auto data = reader_.read(
          primitive.indices, label + " indices", {TINYGLTF_TYPE_SCALAR},
          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
           TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
      indices.resize(data.count);
      for (std::size_t i = 0; i < data.count; ++i) {
        if (data.values[i] >= static_cast<double>(vertex_count))
          fail(label + " indices: index " + std::to_string(static_cast<uint64_t>(data.values[i])) +
               " at position " + std::to_string(i) + " is out of range (" +
               std::to_string(vertex_count) + " vertices)");
        indices[i] = static_cast<uint32_t>(data.values[i]);
      }
    } else {
      indices.resize(vertex_count);
      for (std::size_t i = 0; i < vertex_count; ++i) indices[i] = static_cast<uint32_t>(i);
    }
    if (indices.size() % 3 != 0)
      warn(label + ": " + std::to_string(indices.size()) +
           " indices, not a multiple of 3: the last " + std::to_string(indices.size() % 3) +
           " ignored");
    mesh.triangles.resize(indices.size() / 3);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      mesh.triangles[t] = glm::uvec3(indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]);

    const int joints0 = attribute(primitive, "JOINTS_0");
    const int weights0 = attribute(primitive, "WEIGHTS_0");
    if (skin < 0) {
      if (joints0 >= 0) note(label + ": has JOINTS_0 but its node has no skin: placed rigidly");
      return indexed;
    }
    if (joints0 < 0 || weights0 < 0) {
      warn(label + ": its node has skin " + std::to_string(skin) +
           " but no JOINTS_0/WEIGHTS_0: placed rigidly by the node");
      return indexed;
    }
    part->skin = skin;
    const int joints1 = attribute(primitive, "JOINTS_1");
    const int weights1 = attribute(primitive, "WEIGHTS_1");
    if ((joints1 >= 0) != (weights1 >= 0))
      fail(label + ": JOINTS_1 and WEIGHTS_1 must come together");
    const int sets = joints1 >= 0 ? 2 : 1;
    const int K = 4 * sets;
    mesh.influences_per_vertex = K;
    mesh.joints.assign(vertex_count * K, 0);
    mesh.weights.assign(vertex_count * K, 0.0f);
    const std::size_t joint_count = character_.skins[skin].joints.size();
    for (int set = 0; set < sets; ++set) {
      const std::string j_name = "JOINTS_" + std::to_string(set);
      const std::string w_name = "WEIGHTS_" + std::to_string(set);
      const auto joints = reader_.read(
          set ? joints1 : joints0, label + " " + j_name, {TINYGLTF_TYPE_VEC4},
          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
      const auto weights =
          reader_.read(set ? weights1 : weights0, label + " " + w_name, {TINYGLTF_TYPE_VEC4},
                       {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
      const int weight_type = model_.accessors[set ? weights1 : weights0].componentType;
      if (weight_type != TINYGLTF_COMPONENT_TYPE_FLOAT &&
          !model_.accessors[set ? weights1 : weights0].normalized)
        fail(label + " " + w_name + ": integer weights must be normalized");
      check_count(joints, j_name);
      check_count(weights, w_name);
      for (std::size_t v = 0; v < vertex_count; ++v)
        for (int k = 0; k < 4; ++k) {
          const double w = weights.at(v, k);
          const double j = joints.at(v, k);
          if (w < 0.0)
            fail(label + " " + w_name + ": vertex " + std::to_string(v) + " has negative weight " +
                 std::to_string(w));
          if (j >= static_cast<double>(joint_count)) {
            if (w != 0.0)
              fail(label + " " + j_name + ": vertex " + std::to_string(v) + " joint index " +
                   std::to_string(static_cast<uint64_t>(j)) + " is out of range (skin " +
                   std::to_string(skin) + " has " + std::to_string(joint_count) + " joints)");
            continue;  // unused slot
          }
          mesh.joints[v * K + set * 4 + k] = static_cast<uint16_t>(j);
          mesh.weights[v * K + set * 4 + k] = static_cast<float>(w);
        }
    }
    for (std::size_t v = 0; v < vertex_count; ++v) {
      double sum = 0.0, sum_squares = 0.0;
      for (int k = 0; k < K; ++k) {
        sum += mesh.weights[v * K + k];
        sum_squares += double(mesh.weights[v * K + k]) * mesh.weights[v * K + k];
      }
      if (sum <= 0.0)
        fail(label + " WEIGHTS: vertex " + std::to_string(v) + " has weights that are all zero");
      // Tolerance for unorm8 storage (1/255 per weight).
      if (std::abs(sum - 1.0) > 0.01) {
        ++renormalized_vertices_;
        if (std::abs(sum_squares - 1.0) < 0.01) ++square_normalized_vertices_;
      }
    }
    return indexed;
  }

  void read_animations() {
    for (std::size_t a = 0; a < model_.animations.size(); ++a) {
      const tinygltf::Animation& in = model_.animations[a];
      const std::string label =
          "animation " + std::to_string(a) + (in.name.empty() ? "" : " '" + in.name + "'");
      Animation out;
      out.name = in.name;
      bool morph_ignored = false;
      for (std::size_t c = 0; c < in.channels.size(); ++c) {
        const tinygltf::AnimationChannel& channel = in.channels[c];
        const std::string channel_label = label + " channel " + std::to_string(c);
        if (channel.target_path == "weights") {
          morph_ignored = true;
          continue;
        }
        if (channel.target_node < 0) continue;  // targets something an extension defines
        if (channel.target_node >= static_cast<int>(character_.nodes.size()))
          fail(channel_label + ": node " + std::to_string(channel.target_node) + " does not exist");
        AnimationChannel out_channel;
        out_channel.node = channel.target_node;
        if (channel.target_path == "translation")
          out_channel.path = AnimatedPath::kTranslation;
        else if (channel.target_path == "rotation")
          out_channel.path = AnimatedPath::kRotation;
        else if (channel.target_path == "scale")
          out_channel.path = AnimatedPath::kScale;
        else
          fail(channel_label + ": unknown path '" + channel.target_path + "'");
        if (channel.sampler < 0 || channel.sampler >= static_cast<int>(in.samplers.size()))
          fail(channel_label + ": sampler " + std::to_string(channel.sampler) + " does not exist");
        const tinygltf::AnimationSampler& sampler = in.samplers[channel.sampler];
        if (sampler.interpolation == "LINEAR" || sampler.interpolation.empty())
          out_channel.interpolation = Interpolation::kLinear;
        else if (sampler.interpolation == "STEP")
          out_channel.interpolation = Interpolation::kStep;
        else if (sampler.interpolation == "CUBICSPLINE")
          out_channel.interpolation = Interpolation::kCubicSpline;
        else
          fail(channel_label + ": unknown interpolation '" + sampler.interpolation + "'");
        const auto times = reader_.read(sampler.input, channel_label + " input",
                                        {TINYGLTF_TYPE_SCALAR}, {TINYGLTF_COMPONENT_TYPE_FLOAT});
        const bool rotation = out_channel.path == AnimatedPath::kRotation;
        const auto values = reader_.read(sampler.output, channel_label + " output",
                                         {rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3});
        if (times.count == 0) fail(channel_label + ": no keyframes");
        out_channel.times.resize(times.count);
        for (std::size_t k = 0; k < times.count; ++k) {
          out_channel.times[k] = static_cast<float>(times.values[k]);
          if (k > 0 && !(out_channel.times[k] > out_channel.times[k - 1]))
            fail(channel_label + " input: key times are not strictly increasing at key " +
                 std::to_string(k));
        }
        const std::size_t per_key =
            out_channel.interpolation == Interpolation::kCubicSpline ? 3 : 1;
        if (values.count != times.count * per_key)
          fail(channel_label + " output: " + std::to_string(values.count) + " values for " +
               std::to_string(times.count) + " keys" +
               (per_key == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
        out_channel.values.resize(values.count);
        for (std::size_t k = 0; k < values.count; ++k) {
          glm::dvec4 value(values.at(k, 0), values.at(k, 1), values.at(k, 2),
                           rotation ? values.at(k, 3) : 0.0);
          // Rotation keys must be unit quaternions, but files round them (SimpleSkin stores
          // 0.383, 0.924): normalize, so that slerp sees the rotation the file means.
          // CUBICSPLINE tangents (entries 0 and 2 of each key) are not quaternions.
          const bool is_key_value = per_key == 1 || k % 3 == 1;
          if (rotation && is_key_value) {
            const double length = glm::length(value);
            if (length < 1e-6)
              fail(channel_label + " output: rotation key " + std::to_string(k / per_key) +
                   " is a zero quaternion");
            value /= length;
          }
          out_channel.values[k] = glm::vec4(value);
        }
        out.channels.push_back(std::move(out_channel));
      }
      if (morph_ignored)
        morph_animations_.push_back(in.name.empty() ? "#" + std::to_string(a) : in.name);
      character_.animations.push_back(std::move(out));
    }
  }

  const tinygltf::Model& model_;
  std::string file_;
  GltfLoadOptions options_;
  AccessorReader reader_;
  Character character_;
  std::vector<std::string> morph_meshes_;
  std::vector<std::string> morph_animations_;
  std::set<std::size_t> unindexed_parts_;
  std::size_t renormalized_vertices_ = 0;
  std::size_t square_normalized_vertices_ = 0;
};

// Keeps tinygltf from decoding images when textures are not wanted.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

}  // namespace

Character load_gltf(const std::filesystem::path& path, const GltfLoadOptions& options) {
  const std::string file = path.string();
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) throw InputError(file + ": no such file");
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary) check_glb_container(file, bytes);

  tinygltf::TinyGLTF gltf;
  if (!options.load_textures) gltf.SetImageLoader(skip_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const std::string base_dir = path.parent_path().string();
  const bool ok = binary
                      ? gltf.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                                  static_cast<unsigned int>(bytes.size()), base_dir)
                      : gltf.LoadASCIIFromString(&model, &err, &warn,
                                                 reinterpret_cast<const char*>(bytes.data()),
                                                 static_cast<unsigned int>(bytes.size()), base_dir);
  if (!ok) {
    std::string why = trim(err);
    if (why.empty()) why = trim(warn);
    for (char& c : why)
      if (c == '\n') c = ';';
    // nlohmann::json's messages start with "[json.exception.parse_error.101] ".
    if (why.rfind("[json.exception.", 0) == 0) {
      const std::size_t end = why.find("] ");
      why = "invalid JSON: " + (end == std::string::npos ? why : why.substr(end + 2));
    }
    throw InputError(file + ": not a valid glTF 2.0 file: " +
                     (why.empty() ? std::string("tinygltf failed to parse it") : why));
  }
  CharacterBuilder builder(model, path, options);
  Character character = builder.build();
  for (const std::string& line : split_lines(warn)) character.notes.push_back("warning: " + line);
  return character;
}

}  // namespace skinray
