#include "scenes/gltf_loader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"
#include "scenes/gltf_animation.h"
#include "scenes/gltf_document.h"
#include "scenes/gltf_files.h"
#include "scenes/gltf_materials.h"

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

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

class CharacterBuilder {
 public:
  CharacterBuilder(const tinygltf::Model& model, const std::filesystem::path& path,
                   const GltfLoadOptions& options, const std::vector<gltf::ImageSource>& images,
                   gltf::InputBudget& budget)
      : model_(model),
        file_(path.string()),
        options_(options),
        images_(images),
        budget_(budget),
        reader_(model, file_, budget) {
    character_.name = path.stem().string();
    character_.source = file_;
  }

  Character build() {
    note_extensions();
    read_nodes();
    read_skins();
    gltf::read_materials(model_, images_, options_.load_textures, reader_, budget_, &character_);
    traverse_scene();
    const std::vector<std::string> morph_animations =
        gltf::read_animations(model_, reader_, file_, &character_);
    if (!morph_meshes_.empty()) {
      std::vector<std::string> labels;
      for (int mesh : morph_meshes_) labels.push_back(mesh_label(mesh));
      warn("morph targets ignored (rest shape used): " + join(labels));
    }
    if (!morph_animations.empty())
      warn("morph target animation ignored in " + std::to_string(morph_animations.size()) +
           " animation" + (morph_animations.size() > 1 ? "s: " : ": ") + join(morph_animations));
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
    // A cycle through parents would make world matrices undefined. Each node has at most one
    // parent, so walking up until a node known to reach a root visits every node once: linear
    // however long the chain (walking to the root from every node was quadratic).
    enum : uint8_t { kUnknown, kOnPath, kReachesRoot };
    std::vector<uint8_t> state(count, kUnknown);
    std::vector<int> path;
    for (int i = 0; i < count; ++i) {
      path.clear();
      int n = i;
      for (; n >= 0 && state[n] == kUnknown; n = character_.nodes[n].parent) {
        state[n] = kOnPath;
        path.push_back(n);
      }
      if (n >= 0 && state[n] == kOnPath) fail("node " + std::to_string(n) + " is part of a cycle");
      for (int p : path) state[p] = kReachesRoot;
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
    if (has_targets) morph_meshes_.insert(node.mesh);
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
    auto check_count = [&](const gltf::AccessorReader::Data& data, const std::string& what) {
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

  const tinygltf::Model& model_;
  std::string file_;
  GltfLoadOptions options_;
  const std::vector<gltf::ImageSource>& images_;
  gltf::InputBudget& budget_;
  gltf::AccessorReader reader_;
  Character character_;
  std::set<int> morph_meshes_;
  std::set<std::size_t> unindexed_parts_;
  std::size_t renormalized_vertices_ = 0;
  std::size_t square_normalized_vertices_ = 0;
};

// tinygltf gets no file names and no images (gltf_document.h); should it try, it is refused.
tinygltf::FsCallbacks no_file_access() {
  tinygltf::FsCallbacks callbacks{};
  callbacks.FileExists = [](const std::string&, void*) { return false; };
  callbacks.ExpandFilePath = [](const std::string& path, void*) { return path; };
  callbacks.ReadWholeFile = [](std::vector<unsigned char>*, std::string* err,
                               const std::string& path, void*) {
    if (err) *err += "refused to read " + path + ": the loader reads files itself\n";
    return false;
  };
  callbacks.WriteWholeFile = [](std::string* err, const std::string&,
                                const std::vector<unsigned char>&, void*) {
    if (err) *err += "the loader writes no files\n";
    return false;
  };
  return callbacks;
}

bool no_image_decoding(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                       const unsigned char*, int, void*) {
  return true;
}

}  // namespace

Character load_gltf(const std::filesystem::path& path, const GltfLoadOptions& options) {
  const std::string file = path.string();
  const std::vector<uint8_t> bytes = gltf::read_regular_file(path);
  const gltf::UriResolver files(path, options.allow_outside_uris);
  gltf::Document document = gltf::read_document(bytes, files, options.max_input_bytes);

  tinygltf::TinyGLTF gltf;
  gltf.SetFsCallbacks(no_file_access());
  gltf.SetImageLoader(no_image_decoding, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = gltf.LoadASCIIFromString(&model, &err, &warn, document.tinygltf_json.data(),
                                           static_cast<unsigned int>(document.tinygltf_json.size()),
                                           /*base_dir=*/"");
  if (!ok) {
    std::string why = trim(err);
    if (why.empty()) why = trim(warn);
    for (char& c : why)
      if (c == '\n') c = ';';
    throw InputError(file + ": not a valid glTF 2.0 file: " +
                     (why.empty() ? std::string("tinygltf failed to parse it") : why));
  }
  gltf::restore(document, &model);
  gltf::InputBudget budget(file, options.max_input_bytes, document.backing_bytes);
  CharacterBuilder builder(model, path, options, document.images, budget);
  Character character = builder.build();
  for (const std::string& line : split_lines(warn)) character.notes.push_back("warning: " + line);
  return character;
}

}  // namespace skinray
