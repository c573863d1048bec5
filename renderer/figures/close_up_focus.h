// What the close-up row of a comparison still looks at (compare --focus): a joint's vertices as
// the full view sees them, the box around them, and their errors. A vertex belongs to the joint
// of its largest weight (skinning/joint_regions.h).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/tracing/visible_vertices.h"
#include "skinning/angle_error.h"
#include "skinning/base/bounds.h"
#include "skinning/posing.h"

namespace skinray {

struct FocusRequest {
  enum class Kind {
    kNone,   // no close-ups
    kAuto,   // the joint whose visible vertices have the largest p95 error of the first method
    kJoint,  // the joint `node`
  };
  Kind kind = Kind::kNone;
  int node = -1;  // kJoint: a node find_focus_joint accepts
};

// One method's error against exact over the focus joint's visible vertices.
struct FocusMethodStats {
  NormalMethod method = NormalMethod::kEq2;
  AngleErrorStats vs_exact;
};

struct CloseUpFocus {
  int node = -1;      // into Character::nodes
  std::string joint;  // joint_label of node
  // The posed bounds of the joint's visible vertices (all its vertices when none is visible),
  // grown by a margin: what the close-up frames and the full view marks.
  Bounds region;
  std::size_t visible_vertices = 0;
  std::vector<FocusMethodStats> methods;  // per compared method, in the order given
};

// The joints a focus may name: every node that some vertex of a smooth (not flat-shaded) part
// belongs to, in node order.
std::vector<int> focus_joints(const PreparedCharacter& prepared);

// The node of the joint labelled `name` (joint_label) among focus_joints. Throws InputError
// naming the character and listing the joints for any other name.
int find_focus_joint(const PreparedCharacter& prepared, const std::string& name);

// The focus for `request` (none for kNone, or for kAuto when no vertex of a smooth part is
// visible). `methods`: the compared methods, the first of which ranks the joints for kAuto.
// Flat-shaded parts are left out, as in the error statistics: every method gives their face
// normal. `posed` must hold exact's normals and each method's.
std::optional<CloseUpFocus> choose_focus(const PreparedCharacter& prepared,
                                         const PosedCharacter& posed,
                                         const VisibleVertices& visible,
                                         const FocusRequest& request,
                                         std::span<const NormalMethod> methods);

}  // namespace skinray
