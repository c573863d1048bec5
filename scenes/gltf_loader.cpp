#include "scenes/gltf_loader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <tiny_gltf.h>

#include "scenes/gltf_accessor.h"
#include "scenes/gltf_animation.h"
#include "scenes/gltf_document.h"
#include "scenes/gltf_draco.h"
#include "scenes/gltf_files.h"
#include "scenes/gltf_materials.h"
#include "scenes/gltf_meshopt.h"
#include "scenes/gltf_primitive.h"
#include "skinning/base/printable.h"

namespace skinray {

namespace {

// Extensions whose content the loader handles in full.
constexpr const char* kSupportedExtensions[] = {
    "KHR_mesh_quantization",  // any component type for attributes: the accessor reader handles it
    gltf::kDracoExtension,    // gltf_draco.h decodes the primitives
    "KHR_texture_transform",  // base colour, metallic-roughness and normal textures
    gltf::kMeshoptExtension,  // compressed bufferViews, decoded before anything reads them
};

bool is_supported_extension(const std::string& name) {
  return std::any_of(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                     [&](const char* s) { return name == s; });
}

// Extensions that change only how a surface looks (materials, textures, lights): without them
// the file still has its geometry and motion, and the loader falls back (the core material, a
// base colour for an undecodable texture) with a note, even where the file requires them. Any
// other required extension may change the geometry or the animation (compression, instancing,
// animation pointers, ones we do not know): a file that requires one is refused.
bool changes_appearance_only(const std::string& name) {
  for (const char* prefix : {"KHR_materials_", "KHR_texture_", "EXT_texture_", "MSFT_texture_",
                             "KHR_lights_", "EXT_lights_"})
    if (name.starts_with(prefix)) return true;
  return false;
}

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
                   gltf::InputBudget& budget, const gltf::DecodedViews& decoded_views)
      : model_(model),
        file_(path.string()),
        options_(options),
        images_(images),
        budget_(budget),
        reader_(model, file_, budget, &decoded_views) {
    character_.name = path.stem().string();
    character_.source = file_;
  }

  Character build() {
    note_extensions();
    read_front();
    read_morph_meshes();
    read_nodes();
    read_skins();
    gltf::read_materials(model_, images_, options_, reader_, budget_, &character_);
    traverse_scene();
    gltf::read_animations(model_, reader_, file_, &character_);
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

  // Every extension the file names, in Character::extensions; a required one that may change
  // the geometry or animation and that skinray cannot read refuses the file, up front.
  void note_extensions() {
    std::vector<std::string> names = model_.extensionsUsed;
    for (const std::string& extension : model_.extensionsRequired)
      if (std::find(names.begin(), names.end(), extension) == names.end())
        names.push_back(extension);
    std::vector<std::string> ignored, required, refused;
    for (const std::string& name : names) {
      const bool is_required =
          std::find(model_.extensionsRequired.begin(), model_.extensionsRequired.end(), name) !=
          model_.extensionsRequired.end();
      const bool supported = is_supported_extension(name);
      character_.extensions.push_back({name, is_required, supported});
      if (supported) continue;
      if (is_required && !changes_appearance_only(name))
        refused.push_back(name);
      else
        (is_required ? required : ignored).push_back(name);
    }
    if (!refused.empty())
      fail("requires " + join(refused) +
           ", which skinray cannot read (it may change the geometry or the animation): refused");
    if (!required.empty())
      warn("required extensions not supported, shading falls back to the core material: " +
           join(required));
    if (!ignored.empty()) warn("unsupported extensions ignored: " + join(ignored));
  }

  // VRM 0.x avatars face -Z (its extension is named "VRM"); VRMC_vrm (VRM 1.0) faces glTF's +Z.
  // The extension itself stays unsupported: its note above still names it.
  void read_front() {
    character_.front_faces_minus_z =
        std::find(model_.extensionsUsed.begin(), model_.extensionsUsed.end(), "VRM") !=
        model_.extensionsUsed.end();
  }

  // Each mesh's morph target count (every primitive's, as glTF requires), its default
  // weights and its target names, for the nodes that instance it.
  void read_morph_meshes() {
    morph_meshes_.resize(model_.meshes.size());
    for (std::size_t m = 0; m < model_.meshes.size(); ++m) {
      const tinygltf::Mesh& mesh = model_.meshes[m];
      const std::string label = mesh_label(static_cast<int>(m));
      MorphMesh& out = morph_meshes_[m];
      out.targets = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
      for (std::size_t p = 1; p < mesh.primitives.size(); ++p)
        if (mesh.primitives[p].targets.size() != out.targets)
          fail(label + ": primitive " + std::to_string(p) + " has " +
               std::to_string(mesh.primitives[p].targets.size()) +
               " morph targets, primitive 0 has " + std::to_string(out.targets) +
               " (glTF: every primitive of a mesh has the same number)");
      out.weights = morph_weights(mesh.weights, out.targets, label);
      if (!out.targets) continue;
      if (out.weights.empty()) out.weights.assign(out.targets, 0.0f);  // glTF's default
      out.names.assign(out.targets, "");
      if (!mesh.extras.Has("targetNames")) continue;
      const tinygltf::Value& names = mesh.extras.Get("targetNames");
      bool valid = names.IsArray() && names.ArrayLen() == out.targets;
      for (std::size_t t = 0; valid && t < out.targets; ++t) valid = names.Get(int(t)).IsString();
      if (!valid) {
        warn(label + ": extras.targetNames is not an array of " + std::to_string(out.targets) +
             " strings: its morph targets are unnamed");
        continue;
      }
      // Names reach terminals as the other names do (make_names_printable).
      for (std::size_t t = 0; t < out.targets; ++t)
        out.names[t] = printable(names.Get(int(t)).Get<std::string>());
    }
  }

  // A mesh's or a node's `weights`: one finite number per morph target, or none.
  std::vector<float> morph_weights(const std::vector<double>& weights, std::size_t targets,
                                   const std::string& label) const {
    if (weights.empty()) return {};
    if (weights.size() != targets)
      fail(label + ": " + std::to_string(weights.size()) + " weights for " +
           std::to_string(targets) + " morph targets");
    if (!all_finite(weights)) fail(label + ": NaN or infinite morph weight");
    return std::vector<float>(weights.begin(), weights.end());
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
      read_node_morph_weights(in, label, &out);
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

  // The node's weights, else its mesh's, else zeros (glTF 2.0), and the mesh's target names.
  void read_node_morph_weights(const tinygltf::Node& in, const std::string& label, Node* out) {
    if (in.mesh < 0) {
      if (!in.weights.empty()) fail(label + ": has weights but no mesh");
      return;
    }
    const MorphMesh& mesh = morph_meshes_[in.mesh];
    out->morph_weights =
        morph_weights(in.weights, mesh.targets, label + " (mesh " + std::to_string(in.mesh) + ")");
    if (!mesh.targets) return;
    // Every instance holds its own copy: charged as decoded data, so that many nodes on a mesh
    // of many targets cannot make gigabytes of a small file.
    std::size_t bytes =
        gltf::saturating_multiply(mesh.targets, sizeof(float) + sizeof(std::string));
    for (const std::string& name : mesh.names) bytes = gltf::saturating_add(bytes, name.size());
    budget_.charge(bytes, true, label + " morph weights");
    if (out->morph_weights.empty()) out->morph_weights = mesh.weights;
    out->morph_target_names = mesh.names;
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
    std::size_t non_indexed = 0, no_normals = 0, generated = 0, ignored_tangents = 0;
    std::set<std::string> ignored_target_attributes;
    TangentGenerationReport generation;
    for (std::size_t i = 0; i < character_.parts.size(); ++i) {
      const Part& part = character_.parts[i];
      if (!primitives.insert({part.source_mesh, part.source_primitive}).second) continue;
      non_indexed += unindexed_parts_.count(i);
      no_normals += part.mesh.normals.empty();
      const gltf::PrimitiveRead& read = primitive_reads_.at(i);
      ignored_tangents += read.tangents_ignored;
      ignored_target_attributes.insert(read.ignored_target_attributes.begin(),
                                       read.ignored_target_attributes.end());
      if (part.mesh.tangent_source == RestMesh::TangentSource::kGenerated) {
        ++generated;
        generation.split_vertices += read.generated.split_vertices;
        generation.default_corners += read.generated.default_corners;
      }
    }
    const std::string of_all = " of " + std::to_string(primitives.size()) + " primitives";
    if (non_indexed)
      note(std::to_string(non_indexed) + of_all +
           " not indexed: sequential triangles (coincident vertices are welded at preparation "
           "unless the primitive is flat-shaded)");
    if (no_normals)
      note(std::to_string(no_normals) + of_all +
           " have no NORMAL: flat-shaded as glTF 2.0 requires, unless smoothed normals are asked "
           "for");
    if (ignored_tangents)
      note(std::to_string(ignored_tangents) + of_all +
           " have TANGENT but no NORMAL: tangents ignored, as glTF 2.0 says");
    if (!ignored_target_attributes.empty())
      note("morph target deltas ignored (POSITION, NORMAL and TANGENT are read): " +
           join(std::vector<std::string>(ignored_target_attributes.begin(),
                                         ignored_target_attributes.end())));
    if (generated) {
      std::string line = "tangents generated (MikkTSpace) for " + std::to_string(generated) +
                         of_all + " without TANGENT";
      if (generation.split_vertices)
        line += "; " + std::to_string(generation.split_vertices) +
                " vertices copied where their triangles give them two frames (mirrored UVs)";
      if (generation.default_corners)
        line += "; " + std::to_string(generation.default_corners) +
                " triangle corners without UV area got a default frame";
      note(line);
    }
    if (counts_.renormalized_vertices)
      note(std::to_string(counts_.renormalized_vertices) +
           " vertices have weights whose sum is off one by more than 0.01: normalized at "
           "preparation");
    if (counts_.square_normalized_vertices)
      note(std::to_string(counts_.square_normalized_vertices) +
           " of them have weights whose squares sum to one (a known exporter mistake)");
  }

  void add_mesh_instance(int node_index) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const tinygltf::Mesh& mesh = model_.meshes[node.mesh];
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& primitive = mesh.primitives[p];
      const std::string label = mesh_label(node.mesh) + " primitive " + std::to_string(p);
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
      const gltf::PrimitiveRead read =
          gltf::read_primitive(model_, primitive, node.skin, label, options_.tangents, reader_,
                               &character_, &counts_, &part);
      if (!read.indexed) unindexed_parts_.insert(character_.parts.size());
      primitive_reads_[character_.parts.size()] = read;
      character_.parts.push_back(std::move(part));
    }
  }

  const tinygltf::Model& model_;
  std::string file_;
  GltfLoadOptions options_;
  const std::vector<gltf::ImageSource>& images_;
  gltf::InputBudget& budget_;
  gltf::AccessorReader reader_;
  Character character_;
  struct MorphMesh {
    std::size_t targets = 0;
    std::vector<float> weights;  // the mesh's (zeros when it has none)
    std::vector<std::string> names;
  };
  std::vector<MorphMesh> morph_meshes_;  // by mesh
  std::set<std::size_t> unindexed_parts_;
  std::map<std::size_t, gltf::PrimitiveRead> primitive_reads_;  // by part
  gltf::PrimitiveCounts counts_;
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

// Names reach terminals, titles and text files: their control characters become visible
// escapes (printable) once, here, for every use.
void make_names_printable(tinygltf::Model& model) {
  auto clean = [](auto& items) {
    for (auto& item : items) item.name = printable(item.name);
  };
  clean(model.nodes), clean(model.meshes), clean(model.skins), clean(model.animations);
  clean(model.materials), clean(model.textures), clean(model.images), clean(model.scenes);
  clean(model.accessors), clean(model.bufferViews), clean(model.buffers), clean(model.samplers);
  clean(model.cameras);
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
                     (why.empty() ? std::string("tinygltf failed to parse it") : printable(why)));
  }
  gltf::restore(document, &model);
  make_names_printable(model);
  gltf::InputBudget budget(file, options.max_input_bytes, document.backing_bytes);
  const gltf::DecodedViews decoded_views = gltf::decode_meshopt_views(model, file, budget);
  CharacterBuilder builder(model, path, options, document.images, budget, decoded_views);
  Character character = builder.build();
  for (const std::string& line : split_lines(warn)) character.notes.push_back("warning: " + line);
  // Notes quote the file (names, extension names, tinygltf's words): printable, once, here.
  for (std::string& note : character.notes) note = printable(note);
  return character;
}

}  // namespace skinray
