#include "skinning/joint_regions.h"

#include <cstddef>

namespace skinray {

std::vector<std::vector<int>> dominant_joint_nodes(const PreparedCharacter& prepared) {
  const Character& character = *prepared.character;
  std::vector<std::vector<int>> nodes(prepared.parts.size());
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    const PreparedMesh& mesh = prepared.parts[p];
    const Part& part = character.parts[p];
    if (part.skin < 0) {
      nodes[p].assign(mesh.vertex_count, part.node);
      continue;
    }
    const std::vector<int>& skin_joints = character.skins[part.skin].joints;
    const std::size_t k = static_cast<std::size_t>(mesh.influence_count);
    nodes[p].resize(mesh.vertex_count);
    if (k == 0) {  // rigid skinned part: bone 0 with weight 1
      nodes[p].assign(mesh.vertex_count, skin_joints.empty() ? -1 : skin_joints[0]);
      continue;
    }
    const std::size_t n = mesh.vertex_count;  // slots are slot-major: [slot * n + v]
    for (std::size_t v = 0; v < n; ++v) {
      std::size_t best = v;
      for (std::size_t slot = v + n; slot < k * n; slot += n)
        if (mesh.weight[slot] > mesh.weight[best]) best = slot;
      const std::size_t bone = mesh.joint[best];
      nodes[p][v] = bone < skin_joints.size() ? skin_joints[bone] : -1;
    }
  }
  return nodes;
}

std::string joint_label(const Character& character, int node) {
  if (node < 0 || static_cast<std::size_t>(node) >= character.nodes.size()) return "(none)";
  const std::string& name = character.nodes[static_cast<std::size_t>(node)].name;
  return name.empty() ? "node " + std::to_string(node) : name;
}

}  // namespace skinray
