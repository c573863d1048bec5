#include "scenes/gltf_primitive.h"

#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "scenes/gltf_draco.h"
#include "skinning/base/printable.h"

namespace skinray::gltf {

namespace {

int attribute(const tinygltf::Primitive& primitive, const char* name) {
  const auto it = primitive.attributes.find(name);
  return it == primitive.attributes.end() ? -1 : it->second;
}

// Whether the loader keeps a morph target's deltas of attribute `name`: not of other attributes
// (TEXCOORD_n, COLOR_n), nor of NORMAL and TANGENT where the primitive has none to displace.
bool keeps_deltas(const std::string& name, const RestMesh& mesh) {
  return name == "POSITION" || (name == "NORMAL" && !mesh.normals.empty()) ||
         (name == "TANGENT" && !mesh.tangents.empty());
}

std::vector<glm::vec3>& delta_array(const std::string& name, MorphTarget* target) {
  return name == "POSITION" ? target->positions
         : name == "NORMAL" ? target->normals
                            : target->tangents;
}

// glTF morph targets: per-vertex VEC3 deltas of POSITION, NORMAL and TANGENT (its xyz), float or,
// with KHR_mesh_quantization, BYTE or SHORT (normalized; POSITION also as plain integers).
void read_morph_targets(const tinygltf::Model& model, const tinygltf::Primitive& primitive,
                        const std::string& label, AccessorReader& reader, RestMesh* mesh,
                        std::set<std::string>* ignored) {
  if (primitive.targets.empty()) return;
  auto fail = [&](const std::string& what) { throw InputError(reader.file() + ": " + what); };
  const std::size_t vertex_count = mesh->positions.size();
  // What the targets take once read, charged before any is allocated (one small accessor can
  // serve thousands of targets): the reader charges each accessor's own bytes as it reads it,
  // this adds the targets themselves and the widening of integer deltas to floats.
  std::size_t stored = saturating_multiply(primitive.targets.size(), sizeof(MorphTarget));
  const std::size_t as_floats = saturating_multiply(vertex_count, sizeof(glm::vec3));
  for (const auto& target : primitive.targets)
    for (const auto& [name, index] : target) {
      if (!keeps_deltas(name, *mesh) || index < 0 ||
          index >= static_cast<int>(model.accessors.size()))
        continue;
      const tinygltf::Accessor& a = model.accessors[index];
      const std::size_t declared = accessor_bytes(a.count, a.componentType, a.type);
      if (as_floats > declared) stored = saturating_add(stored, as_floats - declared);
    }
  reader.budget().charge(stored, true, label + " morph targets");

  mesh->morph_targets.resize(primitive.targets.size());
  for (std::size_t t = 0; t < primitive.targets.size(); ++t)
    for (const auto& [name, index] : primitive.targets[t]) {
      if (!keeps_deltas(name, *mesh)) {
        ignored->insert(name == "NORMAL" || name == "TANGENT"
                            ? name + " (the primitive has no " + name + ")"
                            : name);
        continue;
      }
      const std::string what = label + " morph target " + std::to_string(t) + " " + name;
      if (index >= 0 && index < static_cast<int>(model.accessors.size()) &&
          model.accessors[index].count != vertex_count)
        fail(what + " (accessor " + std::to_string(index) +
             "): " + std::to_string(model.accessors[index].count) + " deltas for " +
             std::to_string(vertex_count) + " vertices");
      const auto data = reader.read(index, what, {TINYGLTF_TYPE_VEC3},
                                    {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                     TINYGLTF_COMPONENT_TYPE_SHORT});
      if (model.accessors[index].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT &&
          !model.accessors[index].normalized && name != "POSITION")
        fail(what + " (accessor " + std::to_string(index) + "): integer " + name +
             " deltas must be normalized (KHR_mesh_quantization)");
      std::vector<glm::vec3>& deltas = delta_array(name, &mesh->morph_targets[t]);
      deltas.resize(vertex_count);
      for (std::size_t v = 0; v < vertex_count; ++v)
        deltas[v] = glm::vec3(data.at(v, 0), data.at(v, 1), data.at(v, 2));
    }
}

// `skinray bake`'s attributes (scenes/gltf_bake.h), when the primitive has _EXACT_JOINTS_0:
// every set n of _EXACT_JOINTS_n, _EXACT_WEIGHTS_n, _EXACT_A_n, _EXACT_B_n (VEC4), and the
// gradient scale and precision from extras.skinray_exact. Every accessor is read and its count
// checked, and what is kept charged to the budget, before anything is allocated for it.
void read_baked_exact(const tinygltf::Model& model, const tinygltf::Primitive& primitive,
                      const std::string& label, AccessorReader& reader, RestMesh* mesh) {
  if (attribute(primitive, "_EXACT_JOINTS_0") < 0) return;
  auto fail = [&](const std::string& what) { throw InputError(reader.file() + ": " + what); };
  const std::size_t vertex_count = mesh->positions.size();
  BakedExact baked;
  std::optional<double> scale;
  const tinygltf::Value& extras = primitive.extras;
  if (extras.IsObject() && extras.Has("skinray_exact")) {
    const tinygltf::Value& exact = extras.Get("skinray_exact");
    if (exact.Has("gradient_scale") && exact.Get("gradient_scale").IsNumber())
      scale = exact.Get("gradient_scale").GetNumberAsDouble();
    if (exact.Has("precision") && exact.Get("precision").IsString())
      baked.precision = printable(exact.Get("precision").Get<std::string>());
  }
  while (baked.sets < kMaxInfluences / 4 &&
         attribute(primitive, ("_EXACT_JOINTS_" + std::to_string(baked.sets)).c_str()) >= 0)
    ++baked.sets;
  struct Set {
    AccessorReader::Data joints, weights, a, b;
  };
  std::vector<Set> sets;
  bool integer_gradients = false;
  for (int set = 0; set < baked.sets; ++set) {
    const std::string n = std::to_string(set);
    const auto read = [&](const std::string& name) {
      const int index = attribute(primitive, name.c_str());
      if (index < 0) fail(label + ": " + name + " is missing beside _EXACT_JOINTS_" + n);
      const bool gradient = name.starts_with("_EXACT_A") || name.starts_with("_EXACT_B");
      if (gradient && index < static_cast<int>(model.accessors.size()) &&
          model.accessors[index].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        integer_gradients = true;
      AccessorReader::Data data = reader.read(index, label + " " + name, {TINYGLTF_TYPE_VEC4});
      if (data.count != vertex_count)
        fail(label + " " + name + ": " + std::to_string(data.count) + " values for " +
             std::to_string(vertex_count) + " vertices");
      return data;
    };
    sets.push_back({read("_EXACT_JOINTS_" + n), read("_EXACT_WEIGHTS_" + n), read("_EXACT_A_" + n),
                    read("_EXACT_B_" + n)});
  }
  // Integers mean nothing without their scale; floats are the values themselves.
  if (integer_gradients && (!scale || !std::isfinite(*scale) || !(*scale > 0.0)))
    fail(label +
         " extras.skinray_exact.gradient_scale: normalized integer gradients need a "
         "finite positive scale");
  const double factor = scale && std::isfinite(*scale) && *scale > 0.0 ? *scale : 1.0;
  const std::size_t slots = 4 * static_cast<std::size_t>(baked.sets);
  reader.budget().charge(saturating_multiply(saturating_multiply(vertex_count, slots),
                                             sizeof(uint16_t) + 3 * sizeof(float)),
                         true, label + " baked exact-normal data");
  baked.joints.resize(vertex_count * slots);
  baked.weights.resize(vertex_count * slots);
  baked.a.resize(vertex_count * slots);
  baked.b.resize(vertex_count * slots);
  for (int set = 0; set < baked.sets; ++set) {
    const Set& data = sets[static_cast<std::size_t>(set)];
    const std::string n = std::to_string(set);
    for (std::size_t v = 0; v < vertex_count; ++v)
      for (int c = 0; c < 4; ++c) {
        const std::size_t at = v * slots + 4 * static_cast<std::size_t>(set) + c;
        const double joint = data.joints.at(v, c);
        if (!(joint >= 0.0 && joint <= 65535.0) || joint != std::floor(joint))
          fail(label + " _EXACT_JOINTS_" + n + ": vertex " + std::to_string(v) +
               " has an invalid joint");
        baked.joints[at] = static_cast<uint16_t>(joint);
        baked.weights[at] = static_cast<float>(data.weights.at(v, c));
        baked.a[at] = static_cast<float>(factor * data.a.at(v, c));
        baked.b[at] = static_cast<float>(factor * data.b.at(v, c));
        if (!std::isfinite(baked.weights[at]) || !std::isfinite(baked.a[at]) ||
            !std::isfinite(baked.b[at]))
          fail(label + " _EXACT_*_" + n + ": vertex " + std::to_string(v) +
               " has a non-finite value");
      }
  }
  mesh->baked_exact = std::move(baked);
}

}  // namespace

PrimitiveRead read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& primitive,
                             int skin, const std::string& label, TangentGeneration tangents,
                             AccessorReader& file_reader, Character* character,
                             PrimitiveCounts* counts, Part* part) {
  // KHR_draco_mesh_compression: what its data backs is decoded first, then read as plain data.
  const DecodedAccessors draco = decode_draco_primitive(model, primitive, label, file_reader);
  AccessorReader reader = file_reader.with_decoded(&draco);
  PrimitiveRead result;
  auto fail = [&](const std::string& what) { throw InputError(character->source + ": " + what); };
  auto warn = [&](const std::string& what) { character->notes.push_back("warning: " + what); };
  auto note = [&](const std::string& what) { character->notes.push_back(what); };
  RestMesh& mesh = part->mesh;
  const int position_accessor = attribute(primitive, "POSITION");
  if (position_accessor < 0) fail(label + ": no POSITION attribute");
  const auto positions = reader.read(position_accessor, label + " POSITION", {TINYGLTF_TYPE_VEC3});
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
    const auto normals = reader.read(a, label + " NORMAL", {TINYGLTF_TYPE_VEC3});
    check_count(normals, "NORMAL");
    mesh.normals.resize(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v)
      mesh.normals[v] = glm::vec3(normals.at(v, 0), normals.at(v, 1), normals.at(v, 2));
  }
  auto read_texcoords = [&](int set, std::vector<glm::vec2>* out) {
    const std::string name = "TEXCOORD_" + std::to_string(set);
    const int a = attribute(primitive, name.c_str());
    if (a < 0) return false;
    const auto uvs = reader.read(a, label + " " + name, {TINYGLTF_TYPE_VEC2});
    check_count(uvs, name);
    out->resize(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v)
      (*out)[v] = glm::vec2(uvs.at(v, 0), uvs.at(v, 1));
    return true;
  };
  read_texcoords(0, &mesh.uvs);
  const int normal_texcoord =
      part->material >= 0 ? character->materials[part->material].normal_texcoord : -1;
  bool has_normal_map_uvs = normal_texcoord == 0 && !mesh.uvs.empty();
  if (normal_texcoord > 0)
    has_normal_map_uvs = read_texcoords(normal_texcoord, &mesh.normal_map_uvs);
  if (normal_texcoord >= 0 && !has_normal_map_uvs)
    warn(label + ": its material's normal map reads TEXCOORD_" + std::to_string(normal_texcoord) +
         ", which the primitive lacks: no normal map");
  // The normal texture's KHR_texture_transform, applied to its own copy of the coordinates:
  // generated tangents then follow the texture as it is drawn, and every reader of the map
  // (shading, stats) takes the coordinates as they are.
  if (has_normal_map_uvs && !character->materials[part->material].normal_transform.identity()) {
    if (mesh.normal_map_uvs.empty()) mesh.normal_map_uvs = mesh.uvs;
    const UvTransform& transform = character->materials[part->material].normal_transform;
    for (glm::vec2& uv : mesh.normal_map_uvs) uv = transform.apply(uv);
  }
  if (const int a = attribute(primitive, "TANGENT"); a >= 0) {
    if (mesh.normals.empty()) {
      result.tangents_ignored = true;  // glTF: without NORMAL, tangents are ignored
    } else {
      const auto data = reader.read(a, label + " TANGENT", {TINYGLTF_TYPE_VEC4});
      check_count(data, "TANGENT");
      mesh.tangents.resize(vertex_count);
      for (std::size_t v = 0; v < vertex_count; ++v) {
        // w is +1 or -1; a file that writes another value means its sign (0: +1).
        const float w = data.at(v, 3) < 0.0 ? -1.0f : 1.0f;
        mesh.tangents[v] = glm::vec4(data.at(v, 0), data.at(v, 1), data.at(v, 2), w);
      }
      mesh.tangent_source = RestMesh::TangentSource::kFile;
    }
  }
  // Before anything copies vertices (tangent generation): the copies take their deltas along.
  read_morph_targets(model, primitive, label, reader, &mesh, &result.ignored_target_attributes);
  read_baked_exact(model, primitive, label, reader, &mesh);

  // Last, once every per-vertex attribute is read: generation may copy vertices.
  auto finish = [&](bool indexed) {
    result.indexed = indexed;
    const bool wanted =
        tangents != TangentGeneration::kNone &&
        (has_normal_map_uvs || (tangents == TangentGeneration::kTextured && !mesh.uvs.empty()));
    if (mesh.tangents.empty() && !mesh.normals.empty() && wanted)
      result.generated = generate_tangents(&mesh);
    return result;
  };

  bool indexed = primitive.indices >= 0;
  std::vector<uint32_t> indices;
  if (indexed) {
    const auto data =
        reader.read(primitive.indices, label + " indices", {TINYGLTF_TYPE_SCALAR},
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
    return finish(indexed);
  }
  if (joints0 < 0 || weights0 < 0) {
    warn(label + ": its node has skin " + std::to_string(skin) +
         " but no JOINTS_0/WEIGHTS_0: placed rigidly by the node");
    return finish(indexed);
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
  const std::size_t joint_count = character->skins[skin].joints.size();
  for (int set = 0; set < sets; ++set) {
    const std::string j_name = "JOINTS_" + std::to_string(set);
    const std::string w_name = "WEIGHTS_" + std::to_string(set);
    const auto joints = reader.read(
        set ? joints1 : joints0, label + " " + j_name, {TINYGLTF_TYPE_VEC4},
        {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
    const auto weights =
        reader.read(set ? weights1 : weights0, label + " " + w_name, {TINYGLTF_TYPE_VEC4},
                    {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
    const int weight_type = model.accessors[set ? weights1 : weights0].componentType;
    if (weight_type != TINYGLTF_COMPONENT_TYPE_FLOAT &&
        !model.accessors[set ? weights1 : weights0].normalized)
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
      ++counts->renormalized_vertices;
      if (std::abs(sum_squares - 1.0) < 0.01) ++counts->square_normalized_vertices;
    }
  }
  return finish(indexed);
}

}  // namespace skinray::gltf
