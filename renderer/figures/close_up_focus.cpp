#include "renderer/figures/close_up_focus.h"

#include <algorithm>
#include <map>

#include "skinning/base/input_error.h"
#include "skinning/joint_regions.h"

namespace skinray {

namespace {

// The region's margin: a twentieth of its own diagonal on every side, and at least a fiftieth
// of the character's, so that a joint seen at a few vertices still gets some surroundings.
Bounds grown_region(const Bounds& vertices, const Bounds& character) {
  const float pad =
      std::max(0.05f * glm::length(vertices.extent()), 0.02f * glm::length(character.extent()));
  Bounds region = vertices;
  region.lo -= glm::vec3(pad);
  region.hi += glm::vec3(pad);
  return region;
}

// Per joint: where its vertices are, visible or not, and the visible ones' errors per method.
struct JointVertices {
  Bounds all, visible;
  std::size_t visible_count = 0;
  std::vector<std::vector<double>> angles;  // per method, per visible vertex
};

}  // namespace

std::vector<int> focus_joints(const PreparedCharacter& prepared) {
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(prepared);
  std::vector<int> nodes;
  for (std::size_t p = 0; p < owners.size(); ++p)
    if (!prepared.parts[p].flat_shaded)
      for (int node : owners[p])
        if (node >= 0) nodes.push_back(node);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

int find_focus_joint(const PreparedCharacter& prepared, const std::string& name) {
  const Character& character = *prepared.character;
  const std::vector<int> nodes = focus_joints(prepared);
  std::string listed;
  for (int node : nodes) {
    const std::string label = joint_label(character, node);
    if (label == name) return node;
    listed += (listed.empty() ? "" : ", ") + label;
  }
  throw InputError(character.name + ": no joint '" + name +
                   "' to focus on; the joints are: " + (listed.empty() ? "(none)" : listed));
}

std::optional<CloseUpFocus> choose_focus(const PreparedCharacter& prepared,
                                         const PosedCharacter& posed,
                                         const VisibleVertices& visible,
                                         const FocusRequest& request,
                                         std::span<const NormalMethod> methods) {
  if (request.kind == FocusRequest::Kind::kNone) return std::nullopt;
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(prepared);
  std::map<int, JointVertices> joints;
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    if (prepared.parts[p].flat_shaded) continue;
    const PosedPart& part = posed.parts[p];
    const Vec3Soa& exact = part.normals[method_index(NormalMethod::kExact)];
    for (std::size_t v = 0; v < owners[p].size(); ++v) {
      const int node = owners[p][v];
      if (node < 0 || (request.kind == FocusRequest::Kind::kJoint && node != request.node))
        continue;
      JointVertices& joint = joints[node];
      joint.angles.resize(methods.size());
      const glm::vec3 position = part.positions[v];
      joint.all.extend(position);
      if (!visible.visible(p, v)) continue;
      joint.visible.extend(position);
      ++joint.visible_count;
      for (std::size_t m = 0; m < methods.size(); ++m)
        joint.angles[m].push_back(angle_degrees(
            glm::dvec3(part.normals[method_index(methods[m])][v]), glm::dvec3(exact[v])));
    }
  }

  auto focus_on = [&](int node, const JointVertices& joint) {
    CloseUpFocus focus;
    focus.node = node;
    focus.joint = joint_label(*prepared.character, node);
    focus.region = grown_region(joint.visible_count ? joint.visible : joint.all, posed.bounds);
    focus.visible_vertices = joint.visible_count;
    for (std::size_t m = 0; m < methods.size(); ++m)
      focus.methods.push_back({methods[m], summarize_angles(joint.angles[m])});
    return focus;
  };
  if (request.kind == FocusRequest::Kind::kJoint) {
    const auto joint = joints.find(request.node);
    if (joint == joints.end())
      throw InputError(prepared.character->name + ": joint node " + std::to_string(request.node) +
                       " has no vertices of a smooth part to focus on");
    return focus_on(joint->first, joint->second);
  }
  // kAuto: the largest p95 of the first method; on a tie the first joint in node order.
  const JointVertices* best = nullptr;
  int best_node = -1;
  double best_p95 = -1.0;
  for (const auto& [node, joint] : joints) {
    if (joint.visible_count == 0) continue;
    const double p95 = methods.empty() ? 0.0 : summarize_angles(joint.angles[0]).p95_deg;
    if (p95 > best_p95) best = &joint, best_node = node, best_p95 = p95;
  }
  if (!best) return std::nullopt;
  return focus_on(best_node, *best);
}

}  // namespace skinray
