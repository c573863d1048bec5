// builtin_gltf [--unskinned] [--lean] NAME RESOLUTION OUT.gltf: writes a built-in character (its
// nodes, skin, meshes with positions, normals, tangents, JOINTS_0/WEIGHTS_0, indices and morph
// targets, and its animations, weights channels included) as a glTF file with a data-URI buffer,
// so that the glTF tools (gltf-transform, gltfpack, three.js) can read it.
//   --unskinned  no skin and no JOINTS_0/WEIGHTS_0: each mesh on a plain child of its part's
//                node (a morph-only character, as the three.js animals are)
//   --lean       a second target "lean" on every morphing part (a shear, with its exact normal
//                deltas), default weight 0.5, keyed by the weights channels: two targets blend
// Test-only: tests/data/compressed/regenerate*.sh and tests/data/morph/regenerate.sh run it.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <string_view>

#include "scenes/builtin_characters.h"
#include "scenes/builtin_gltf.h"

using namespace skinray;

namespace {

// The "lean" target on every part with targets: d(p) = S (p - c), S shearing x by 0.15 (y - c_y)
// about the mesh's centre c. The map p + d(p) is affine, so its normal is exactly
// normalize((I + S)^-T n) and its tangent (I + S) t: deltas a test can trust at any weight.
// Weights channels get a second column: 0.25, 0.75, 0 at their three keys, or 0 elsewhere.
void add_lean_target(Character& character) {
  glm::mat3 shear(1.0f);
  shear[1][0] = 0.15f;  // column y, row x
  const glm::mat3 normal_map = glm::transpose(glm::inverse(shear));
  std::set<int> nodes;
  for (Part& part : character.parts) {
    RestMesh& mesh = part.mesh;
    if (mesh.morph_targets.empty()) continue;
    nodes.insert(part.node);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 centre = 0.5f * (lo + hi);
    const std::vector<glm::vec3> normals = smooth_normals(mesh);
    MorphTarget lean;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      lean.positions.push_back(shear * (mesh.positions[v] - centre) - (mesh.positions[v] - centre));
      lean.normals.push_back(glm::normalize(normal_map * normals[v]) - normals[v]);
      if (!mesh.tangents.empty()) {
        const glm::vec3 t(mesh.tangents[v]);
        lean.tangents.push_back(shear * t - t);
      }
    }
    mesh.morph_targets.push_back(std::move(lean));
  }
  for (int n : nodes) {
    character.nodes[n].morph_weights.push_back(0.5f);
    character.nodes[n].morph_target_names.push_back("lean");
  }
  for (Animation& animation : character.animations)
    for (AnimationChannel& channel : animation.channels) {
      if (channel.path != AnimatedPath::kWeights || !nodes.count(channel.node)) continue;
      const std::size_t count = channel.weight_count;
      const std::size_t entries = channel.weights.size() / count;
      const bool cubic = channel.interpolation == Interpolation::kCubicSpline;
      std::vector<float> widened;
      for (std::size_t e = 0; e < entries; ++e) {
        widened.insert(widened.end(), channel.weights.begin() + e * count,
                       channel.weights.begin() + (e + 1) * count);
        const std::size_t key = cubic ? e / 3 : e;
        const bool value = !cubic || e % 3 == 1;
        const float keyed[] = {0.25f, 0.75f, 0.0f};
        widened.push_back(value && key < 3 ? keyed[key] : 0.0f);
      }
      channel.weights = std::move(widened);
      ++channel.weight_count;
    }
}

}  // namespace

int main(int argc, char** argv) {
  BuiltinGltfOptions options;
  bool lean = false;
  int first = 1;
  for (; first < argc && std::string_view(argv[first]).starts_with("--"); ++first) {
    const std::string_view flag = argv[first];
    if (flag == "--unskinned") {
      options.unskinned = true;
    } else if (flag == "--lean") {
      lean = true;
    } else {
      first = argc;  // unknown flag: usage
    }
  }
  if (argc - first != 3) {
    std::fprintf(stderr, "usage: builtin_gltf [--unskinned] [--lean] NAME RESOLUTION OUT.gltf\n");
    return 2;
  }
  Character character = make_builtin_character(argv[first], std::atoi(argv[first + 1]));
  if (lean) add_lean_target(character);
  std::ofstream(argv[first + 2]) << builtin_to_gltf(character, options).gltf_text();
  return 0;
}
