#include "skinning/method_agreement.h"

#include <algorithm>
#include <map>

#include "skinning/angle_error.h"
#include "skinning/joint_regions.h"

namespace skinray {

bool rigid_skin(const PreparedCharacter& prepared) {
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    if (prepared.character->parts[p].skin < 0) continue;
    const PreparedMesh& mesh = prepared.parts[p];
    for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
      int influences = 0;
      for (int k = 0; k < mesh.influence_count; ++k)
        influences += mesh.weight[std::size_t(k) * mesh.vertex_count + v] > 0.0f;
      if (influences > 1) return false;
    }
  }
  return true;
}

double largest_angle_between(const PreparedCharacter& prepared, const PosedCharacter& posed,
                             NormalMethod a, NormalMethod b) {
  const std::vector<std::vector<double>> angles =
      grouped_angles(prepared, posed, a, b, one_group(prepared));
  return angles[0].empty() ? 0.0 : *std::max_element(angles[0].begin(), angles[0].end());
}

std::vector<std::vector<NormalMethod>> agreeing_methods(const PreparedCharacter& prepared,
                                                        const PosedCharacter& posed,
                                                        std::span<const NormalMethod> methods) {
  std::vector<std::vector<NormalMethod>> groups;
  for (NormalMethod method : methods) {
    auto same = std::find_if(groups.begin(), groups.end(), [&](const auto& group) {
      return largest_angle_between(prepared, posed, group.front(), method) <= kAgreementDeg;
    });
    if (same != groups.end())
      same->push_back(method);
    else
      groups.push_back({method});
  }
  return groups;
}

std::string joined_names(std::span<const NormalMethod> group) {
  std::string names;
  for (NormalMethod method : group)
    names += (names.empty() ? "" : " = ") + std::string(method_name(method));
  return names;
}

std::vector<LabelledMethod> one_per_group(std::span<const NormalMethod> methods,
                                          const std::vector<std::vector<NormalMethod>>& groups) {
  const auto listed = [&](NormalMethod m) {
    return std::find(methods.begin(), methods.end(), m) != methods.end();
  };
  std::vector<LabelledMethod> rows;
  for (NormalMethod method : methods) {
    std::string label(method_name(method));
    for (const std::vector<NormalMethod>& group : groups)
      if (std::find(group.begin(), group.end(), method) != group.end()) {
        const NormalMethod first = *std::find_if(group.begin(), group.end(), listed);
        label = first == method ? joined_names(group) : "";  // else in its group's row
      }
    if (!label.empty()) rows.push_back({method, label});
  }
  return rows;
}

std::vector<FlippedRegion> flipped_regions(const PreparedCharacter& prepared,
                                           const PosedCharacter& posed, NormalMethod method) {
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(prepared);
  // One group per joint node that owns a vertex, in node order.
  std::map<int, int> group_of_node;
  for (const std::vector<int>& part : owners)
    for (int node : part) group_of_node.emplace(node, 0);
  std::vector<int> nodes;
  for (auto& [node, group] : group_of_node) group = int(nodes.size()), nodes.push_back(node);
  VertexGroups groups;
  groups.count = nodes.size();
  for (const std::vector<int>& part : owners) {
    std::vector<int>& group_of = groups.group_of.emplace_back(part.size());
    for (std::size_t v = 0; v < part.size(); ++v) group_of[v] = group_of_node.at(part[v]);
  }
  const std::vector<std::vector<double>> angles =
      grouped_angles(prepared, posed, method, NormalMethod::kExact, groups);
  std::vector<FlippedRegion> flipped;
  for (std::size_t g = 0; g < nodes.size(); ++g) {
    const auto count =
        std::count_if(angles[g].begin(), angles[g].end(), [](double a) { return a > kFlippedDeg; });
    if (count > 0) flipped.push_back({nodes[g], std::size_t(count)});
  }
  std::stable_sort(
      flipped.begin(), flipped.end(),
      [](const FlippedRegion& a, const FlippedRegion& b) { return a.vertices > b.vertices; });
  return flipped;
}

std::string flipped_summary(const Character& character, NormalMethod method,
                            std::span<const FlippedRegion> regions) {
  constexpr std::size_t kNamed = 8;
  std::size_t count = 0;
  std::string where;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    count += regions[r].vertices;
    if (r < kNamed)
      where += (r ? ", " : "") + joint_label(character, regions[r].node) + " (" +
               std::to_string(regions[r].vertices) + ")";
  }
  if (regions.size() > kNamed)
    where += " and " + std::to_string(regions.size() - kNamed) + " more joints";
  return std::string(method_name(method)) + " has " + std::to_string(count) +
         " vertices more than 90 degrees from exact, at " + where;
}

MethodAgreement method_agreement(const PreparedCharacter& prepared, const PosedCharacter& posed,
                                 std::span<const NormalMethod> methods) {
  std::vector<NormalMethod> with_exact = {NormalMethod::kExact};
  for (NormalMethod m : methods)
    if (m != NormalMethod::kExact) with_exact.push_back(m);
  MethodAgreement agreement;
  agreement.groups = agreeing_methods(prepared, posed, with_exact);
  agreement.rigid_skin = rigid_skin(prepared);
  for (std::size_t m = 1; m < with_exact.size(); ++m) {
    std::vector<FlippedRegion> regions = flipped_regions(prepared, posed, with_exact[m]);
    if (!regions.empty()) agreement.flipped.push_back({with_exact[m], std::move(regions)});
  }
  agreement.note = agreement_note(agreement.groups, agreement.rigid_skin);
  return agreement;
}

std::string agreement_note(const std::vector<std::vector<NormalMethod>>& groups, bool rigid_skin) {
  if (groups.size() == 1 && groups.front().size() > 1)
    return rigid_skin ? "rigid skin: every method gives the same normals"
                      : "every method gives the same normals here";
  std::string note;
  for (const std::vector<NormalMethod>& group : groups) {
    if (group.size() < 2) continue;
    const bool eq3_blended = group.size() == 2 &&
                             std::count(group.begin(), group.end(), NormalMethod::kEq3) == 1 &&
                             std::count(group.begin(), group.end(), NormalMethod::kBlended) == 1;
    note += (note.empty() ? "" : "; ") + joined_names(group) +
            (eq3_blended ? " here: no bone scales" : " here");
  }
  return note;
}

}  // namespace skinray
