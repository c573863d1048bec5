#include "skinning/joint_error_stats.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "skinning/joint_regions.h"

namespace skinray {

std::vector<JointErrorStats> joint_error_stats(const PreparedCharacter& prepared,
                                               const PosedCharacter& posed,
                                               std::span<const NormalMethod> methods,
                                               NormalMethod rank_by) {
  if (std::find(methods.begin(), methods.end(), rank_by) == methods.end())
    throw std::invalid_argument("joint_error_stats: rank_by '" + std::string(method_name(rank_by)) +
                                "' is not among the methods");
  // Joints in node order, numbered densely as the groups of grouped_angles.
  const std::vector<std::vector<int>> nodes = dominant_joint_nodes(prepared);
  std::map<int, int> group_of_node;
  for (const std::vector<int>& part : nodes)
    for (int node : part) group_of_node.emplace(node, 0);
  std::vector<JointErrorStats> joints;
  for (auto& [node, group] : group_of_node) {
    group = static_cast<int>(joints.size());
    JointErrorStats joint;
    joint.node = node;
    joint.name = joint_label(*prepared.character, node);
    joints.push_back(std::move(joint));
  }
  VertexGroups groups;
  groups.count = joints.size();
  for (const std::vector<int>& part : nodes) {
    std::vector<int>& group_of = groups.group_of.emplace_back(part.size());
    for (std::size_t v = 0; v < part.size(); ++v) {
      group_of[v] = group_of_node.at(part[v]);
      ++joints[static_cast<std::size_t>(group_of[v])].vertices;
    }
  }
  const bool limit = has_limit_normals(prepared, posed);
  for (JointErrorStats& joint : joints) joint.has_limit = limit;
  for (NormalMethod m : methods) {
    const int i = method_index(m);
    const std::vector<std::vector<double>> vs_exact =
        grouped_angles(prepared, posed, m, NormalMethod::kExact, groups);
    const std::vector<std::vector<double>> vs_recomputed =
        grouped_angles(prepared, posed, m, NormalMethod::kRecomputed, groups);
    for (std::size_t g = 0; g < joints.size(); ++g) {
      joints[g].vs_exact[i] = summarize_angles(vs_exact[g]);
      joints[g].vs_recomputed[i] = summarize_angles(vs_recomputed[g]);
    }
    if (!limit) continue;
    const std::vector<std::vector<double>> vs_limit =
        grouped_angles(prepared, posed, m, NormalMethod::kLimit, groups);
    for (std::size_t g = 0; g < joints.size(); ++g)
      joints[g].vs_limit[i] = summarize_angles(vs_limit[g]);
  }
  const int r = method_index(rank_by);
  std::stable_sort(joints.begin(), joints.end(),
                   [r](const JointErrorStats& a, const JointErrorStats& b) {
                     const AngleErrorStats &sa = a.vs_exact[r], &sb = b.vs_exact[r];
                     if (sa.p95_deg != sb.p95_deg) return sa.p95_deg > sb.p95_deg;
                     if (sa.mean_deg != sb.mean_deg) return sa.mean_deg > sb.mean_deg;
                     return a.node < b.node;
                   });
  return joints;
}

}  // namespace skinray
