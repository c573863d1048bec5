// A skinned character as plain data: node hierarchy, skins, meshes, animations, materials.
// scenes/ fills it (from glTF or procedurally); skinning/ prepares and poses it. No I/O here.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "skinning/base/input_error.h"

namespace skinray {

// Most influences a vertex may carry, in the file (JOINTS_0/1) and in the extended list
// that the exact method uses.
inline constexpr int kMaxInfluences = 8;

// A node's local transform. glTF nodes have either TRS or a matrix; a matrix node is not
// animatable, so `matrix` overrides TRS when set.
struct NodeTransform {
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // w, x, y, z
  glm::dvec3 scale{1.0};
  std::optional<glm::dmat4> matrix;
};

struct Node {
  std::string name;
  int parent = -1;  // index into Character::nodes, -1 for a root
  NodeTransform rest;
  // Morph weights of the node's mesh when it has morph targets (one per target; empty when it
  // has none): the node's `weights`, else the mesh's, else zeros (glTF 2.0). An animation's
  // `weights` channel replaces them while it plays.
  std::vector<float> morph_weights;
  // Names of those targets (the mesh's extras.targetNames; "" where the file names none).
  std::vector<std::string> morph_target_names;
  // Weights set by hand (`--morph NAME=W`), over the file's and the animation's: NaN where not
  // set; empty when none is. morph_weights_at() (animation.h) applies them.
  std::vector<float> morph_weight_overrides;
};

// world(joint_i) * inverse_bind[i] is bone i's matrix (glTF 2.0, skins).
struct Skin {
  std::string name;
  std::vector<int> joints;               // node indices
  std::vector<glm::dmat4> inverse_bind;  // one per joint (identity when the file has none)
};

enum class Interpolation { kLinear, kStep, kCubicSpline };
enum class AnimatedPath { kTranslation, kRotation, kScale, kWeights };

// One sampler bound to one node property. `values` holds xyz (w unused) for translation and
// scale, quaternion xyzw for rotation; for CUBICSPLINE three entries per key:
// in-tangent, value, out-tangent (glTF order). A `weights` channel (the node's morph weights)
// holds its keys in `weights` instead, weight_count per entry, entries as for `values`.
struct AnimationChannel {
  int node = -1;
  AnimatedPath path = AnimatedPath::kTranslation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;       // strictly increasing seconds
  std::vector<glm::vec4> values;  // times.size() (x3 for CUBICSPLINE); empty for kWeights
  int weight_count = 0;           // kWeights: the node's target count
  std::vector<float> weights;     // kWeights: times.size() (x3) * weight_count, entry-major
};

struct Animation {
  std::string name;
  std::vector<AnimationChannel> channels;
  // A clip runs from 0 to its last key (glTF 2.0: each channel holds its first key's value
  // before that key and its last key's after), so every time in [0, end_time()] is valid and
  // end_time() is its length; a clip whose keys start later holds the first pose until then.
  double end_time() const;        // last key time over all channels (0 when none, never < 0)
  double first_key_time() const;  // first key time over all channels (0 when none)
};

// One morph target of a primitive (glTF mesh.primitives[].targets[k]): per-vertex displacements
// added, times the target's weight, to the rest attributes before skinning. Each array is empty
// when the target does not have that attribute, else one per vertex.
struct MorphTarget {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec3> tangents;  // xyz only: a target does not change the handedness
};

// The exact method's data a file carries from `skinray bake` (scenes/gltf_bake.h): per vertex
// `sets` groups of 4 slots (vertex-major: slot k of vertex v at v * 4 * sets + k) of joint,
// weight and the gradient scalars a, b (decoded, times the gradient scale) in the frame of the
// vertex's NORMAL. Read to check it (`stats --baked`), never to pose.
struct BakedExact {
  int sets = 0;
  std::string precision;  // "float", "snorm16", "snorm8" (extras.skinray_exact.precision)
  std::vector<uint16_t> joints;
  std::vector<float> weights, a, b;
};

// Rest geometry of one primitive, as supplied (before welding and preparation).
// One array per attribute; per-vertex influences are `influences_per_vertex` entries each,
// vertex-major: joints[v * K + k].
struct RestMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // empty: computed (area-weighted over the welded surface)
  std::vector<glm::vec2> uvs;      // TEXCOORD_0; empty: untextured
  // The normal map's texture coordinates when it reads another set than uvs (TEXCOORD_n, n > 0);
  // empty otherwise. normal_map_texcoords() picks the right one.
  std::vector<glm::vec2> normal_map_uvs;
  // xyz the tangent, w = +-1 its handedness (glTF TANGENT: bitangent = w (normal x tangent));
  // empty: none. From the file, or generated (MikkTSpace) for a normal-mapped primitive.
  std::vector<glm::vec4> tangents;
  enum class TangentSource { kNone, kFile, kGenerated };
  TangentSource tangent_source = TangentSource::kNone;
  std::vector<glm::uvec3> triangles;
  int influences_per_vertex = 0;  // 0..kMaxInfluences; 0 means rigid (bone 0, weight 1)
  std::vector<uint16_t> joints;   // index into the part's bone palette (skin joint list)
  std::vector<float> weights;     // as stored; preparation normalizes them
  // The primitive's morph targets, as many as the node's morph_weights (glTF: every primitive
  // of a mesh has the same number).
  std::vector<MorphTarget> morph_targets;
  // A baked file's exact-normal data (`skinray bake`); nullopt when the file has none.
  std::optional<BakedExact> baked_exact;

  const std::vector<glm::vec2>& normal_map_texcoords() const {
    return normal_map_uvs.empty() ? uvs : normal_map_uvs;
  }

  // Appends a copy of vertex v, every per-vertex attribute with it; returns its index.
  uint32_t append_copy(uint32_t v) {
    const uint32_t copy = static_cast<uint32_t>(positions.size());
    positions.push_back(positions[v]);
    if (!normals.empty()) normals.push_back(normals[v]);
    if (!uvs.empty()) uvs.push_back(uvs[v]);
    if (!normal_map_uvs.empty()) normal_map_uvs.push_back(normal_map_uvs[v]);
    if (!tangents.empty()) tangents.push_back(tangents[v]);
    const std::size_t k = static_cast<std::size_t>(influences_per_vertex);
    for (std::size_t i = 0; i < k; ++i) {
      joints.push_back(joints[v * k + i]);
      weights.push_back(weights[v * k + i]);
    }
    if (baked_exact) {
      BakedExact& b = *baked_exact;
      const std::size_t slots = 4 * static_cast<std::size_t>(b.sets);
      for (std::size_t i = 0; i < slots; ++i) {
        b.joints.push_back(b.joints[v * slots + i]);
        b.weights.push_back(b.weights[v * slots + i]);
        b.a.push_back(b.a[v * slots + i]);
        b.b.push_back(b.b[v * slots + i]);
      }
    }
    for (MorphTarget& target : morph_targets) {
      if (!target.positions.empty()) target.positions.push_back(target.positions[v]);
      if (!target.normals.empty()) target.normals.push_back(target.normals[v]);
      if (!target.tangents.empty()) target.tangents.push_back(target.tangents[v]);
    }
    return copy;
  }
};

// 8-bit samples: sRGB-encoded colour as a base colour texture, linear data as a normal map.
struct Texture {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> pixels;  // row-major, top row first
};

// glTF's KHR_texture_transform of a texture's coordinates: uv' = T(offset) R(rotation) S(scale) uv,
// with R = [cos r, sin r; -sin r, cos r] as the extension writes it (rows), so that a positive
// rotation turns the texture counter-clockwise in UV space.
struct UvTransform {
  glm::vec2 offset{0.0f};
  float rotation = 0.0f;  // radians
  glm::vec2 scale{1.0f};

  bool identity() const {
    return offset == glm::vec2(0.0f) && rotation == 0.0f && scale == glm::vec2(1.0f);
  }
  glm::vec2 apply(glm::vec2 uv) const {
    const glm::vec2 s = scale * uv;
    const float c = std::cos(rotation), n = std::sin(rotation);
    return glm::vec2(c * s.x + n * s.y, -n * s.x + c * s.y) + offset;
  }
};

struct Material {
  std::string name;
  glm::vec4 base_color_factor{1.0f};  // linear
  int base_color_texture = -1;        // index into Character::textures
  UvTransform base_color_transform;   // KHR_texture_transform of the base colour texture
  // glTF normalTexture: tangent-space normals (linear data). normal_texcoord is the TEXCOORD_n
  // it reads, -1 when the material has none (or an unusable one, with a warning); tangents are
  // generated over that set whether or not its pixels are decoded. normal_texture indexes
  // Character::textures, -1 when not decoded (textures not loaded, or undecodable: a warning).
  int normal_texcoord = -1;
  int normal_texture = -1;
  float normal_scale = 1.0f;  // scales the map's x and y
  // The normal texture's KHR_texture_transform. The loader applies it to the part's
  // normal-map coordinates (RestMesh::normal_map_uvs) before tangents are generated over them,
  // so that the tangent frame follows the texture as drawn; shading reads those as they are.
  UvTransform normal_transform;
  // glTF's metallic-roughness model, in [0, 1] (the specification's defaults are 1 and 1);
  // metallic_roughness_texture (TEXCOORD_0; B: metallic, G: roughness, linear) scales them, -1
  // when not decoded (it is only for `--material gltf`).
  float metallic_factor = 1.0f;
  float roughness_factor = 1.0f;
  int metallic_roughness_texture = -1;
  UvTransform metallic_roughness_transform;
};

// One primitive of one mesh instance. Skinned when `skin >= 0` (the node's own transform is
// then ignored, as glTF says); otherwise placed rigidly by world(node).
struct Part {
  std::string name;
  int node = -1;
  int skin = -1;
  int material = -1;  // -1: default grey
  RestMesh mesh;
  // Where the part came from in a file (instances of one mesh share these); -1 otherwise.
  int source_mesh = -1;
  int source_primitive = -1;
};

// An extension a file names (extensionsUsed or extensionsRequired), and whether skinray reads it.
struct FileExtension {
  std::string name;
  bool required = false;
  bool supported = false;
};

struct Character {
  std::string name;                       // "arm", or the file's stem
  std::string source;                     // file path, or "built-in"
  std::vector<FileExtension> extensions;  // a file's, in its order; none for built-ins
  std::vector<Node> nodes;
  std::vector<Skin> skins;
  std::vector<Part> parts;  // in scene traversal order
  std::vector<Animation> animations;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  // Time that best shows the methods' differences (built-ins: the most bent pose).
  std::optional<double> showcase_time;
  // The front faces -Z instead of glTF's +Z (VRM 0.x avatars); front_direction() reads it.
  bool front_faces_minus_z = false;
  // What loading did that a user should know: welded, computed, ignored (one line each); those
  // that start with kWarningPrefix are warnings (load_warnings).
  std::vector<std::string> notes;
};

inline constexpr std::string_view kWarningPrefix = "warning: ";

// The notes that are warnings (what was dropped or could not be read: morph targets, primitive
// modes, textures), without the prefix: what every command prints and every JSON lists.
inline std::vector<std::string> load_warnings(const Character& character) {
  std::vector<std::string> warnings;
  for (const std::string& note : character.notes)
    if (note.starts_with(kWarningPrefix)) warnings.push_back(note.substr(kWarningPrefix.size()));
  return warnings;
}

}  // namespace skinray
