#include "renderer/figures/close_up_focus.h"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "renderer/figures/close_up_view.h"

#include "skinning/base/input_error.h"
#include "skinning/joint_regions.h"
#include "skinning/name_match.h"

namespace skinray {

namespace {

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
  std::vector<std::string> labels;
  for (int node : nodes) labels.push_back(joint_label(character, node));
  const NameMatch match = match_name(name, labels);
  if (match.exact) return nodes[match.names.front()];
  throw InputError(character.name + ": " +
                   unmatched_name_message("joint", name, labels, match,
                                          "skinray stats --by-joint --json lists every joint"));
}

bool can_be_focus(const JointVisibleError& joint, double figure_pixels) {
  return joint.visible_error > 0.0 && joint.pixels >= kMinFocusShare * figure_pixels;
}

FocusChoice choose_focus(const PreparedCharacter& prepared, const PosedCharacter& posed,
                         const VisibleVertices& visible, std::vector<JointVisibleError> candidates,
                         const FocusRequest& request, std::span<const NormalMethod> methods,
                         double figure_pixels, const Camera& camera, int width, int height) {
  FocusChoice choice;
  choice.candidates = std::move(candidates);
  if (request.kind == FocusRequest::Kind::kNone) return choice;
  int node = request.node;
  if (request.kind == FocusRequest::Kind::kAuto) {
    node = -1;
    for (const JointVisibleError& joint : choice.candidates)
      if (can_be_focus(joint, figure_pixels)) {
        node = joint.node;
        break;
      }
    if (node < 0) {
      char reason[160];
      std::snprintf(
          reason, sizeof reason,
          "no close-up: no joint covering %.1f%% of the figure shows more than %g degrees "
          "of error",
          100.0 * kMinFocusShare, kVisibleErrorFloorDeg);
      choice.no_focus_reason = reason;
      return choice;
    }
  }

  // The joint's vertices: where they are, visible or not, and the visible ones' errors.
  const std::vector<std::vector<int>> owners = dominant_joint_nodes(prepared);
  JointVertices joint;
  joint.angles.resize(methods.size());
  bool any = false;
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    if (prepared.parts[p].flat_shaded) continue;
    const PosedPart& part = posed.parts[p];
    const Vec3Soa& exact = part.normals[method_index(NormalMethod::kExact)];
    for (std::size_t v = 0; v < owners[p].size(); ++v) {
      if (owners[p][v] != node) continue;
      any = true;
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
  if (!any)
    throw InputError(prepared.character->name + ": joint node " + std::to_string(node) +
                     " has no vertices of a smooth part to focus on");
  CloseUpFocus& focus = choice.focus.emplace();
  focus.node = node;
  focus.joint = joint_label(*prepared.character, node);
  focus.region = joint.visible_count ? joint.visible : joint.all;
  focus.visible_vertices = joint.visible_count;
  for (std::size_t m = 0; m < methods.size(); ++m)
    focus.methods.push_back({methods[m], summarize_angles(joint.angles[m])});
  for (const JointVisibleError& seen : choice.candidates)
    if (seen.node == node) focus.visible = seen;
  if (focus.visible) {
    focus.screen_lo = focus.visible->lo, focus.screen_hi = focus.visible->hi;
  } else if (const std::optional<PanelRect> shown =
                 region_on_image(camera, focus.region, width, height)) {
    focus.screen_lo = {float(shown->x), float(shown->y)};
    focus.screen_hi = {float(shown->x + shown->width), float(shown->y + shown->height)};
  } else {
    focus.screen_lo = {0.0f, 0.0f}, focus.screen_hi = {float(width), float(height)};
  }
  return choice;
}

}  // namespace skinray
