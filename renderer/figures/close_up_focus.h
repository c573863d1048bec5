// What the close-up row of a comparison still looks at (compare --focus): the joint that puts
// the most error on screen in the full view (renderer/tracing/visible_error.h), the pixels it
// covers there, its visible vertices and their errors. A vertex belongs to the joint of its
// largest weight (skinning/joint_regions.h).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/tracing/visible_error.h"
#include "renderer/tracing/visible_vertices.h"
#include "scenes/camera.h"
#include "skinning/angle_error.h"
#include "skinning/base/bounds.h"
#include "skinning/posing.h"

namespace skinray {

struct FocusRequest {
  enum class Kind {
    kNone,   // no close-ups
    kAuto,   // the joint with the largest visible error of the first method (visible_error.h)
             // among those covering at least kMinFocusShare of the figure
    kJoint,  // the joint `node`
  };
  Kind kind = Kind::kNone;
  int node = -1;  // kJoint: a node find_focus_joint accepts
};

// kAuto leaves out a joint that covers less than this share of the figure's pixels (those where
// the full view hits the character): a few pixels are no close-up.
inline constexpr double kMinFocusShare = 0.005;

// True when kAuto may choose `joint`: it covers at least kMinFocusShare of `figure_pixels` and
// shows some visible error.
bool can_be_focus(const JointVisibleError& joint, double figure_pixels);

// One method's error against exact over the focus joint's visible vertices.
struct FocusMethodStats {
  NormalMethod method = NormalMethod::kEq2;
  AngleErrorStats vs_exact;
};

struct CloseUpFocus {
  int node = -1;      // into Character::nodes
  std::string joint;  // joint_label of node
  // The posed bounds of the joint's visible vertices (all its vertices when none is visible),
  // relative to PosedCharacter::origin.
  Bounds region;
  // What the close-up must show, in the full view's pixel coordinates: the pixels the joint
  // covers there (all of it that is seen), or (not seen) its region's projection.
  glm::vec2 screen_lo{0.0f}, screen_hi{0.0f};
  // Its share of the full view's visible error; none when the view does not see it.
  std::optional<JointVisibleError> visible;
  std::size_t visible_vertices = 0;
  std::vector<FocusMethodStats> methods;  // per compared method, in the order given
};

// The joints a focus may name: every node that some vertex of a smooth (not flat-shaded) part
// belongs to, in node order.
std::vector<int> focus_joints(const PreparedCharacter& prepared);

// The node of the joint labelled exactly `name` (joint_label) among focus_joints. Throws
// InputError naming the character for any other name, with the joints it may have meant
// (match_name: "LeftArm" for "mixamorig:LeftArm") or else at most 10 of them.
int find_focus_joint(const PreparedCharacter& prepared, const std::string& name);

// The focus of a still and the joints it was chosen from.
struct FocusChoice {
  // Every joint of a smooth part the full view sees, the largest visible error first (of the
  // first compared method): what kAuto ranks.
  std::vector<JointVisibleError> candidates;
  std::optional<CloseUpFocus> focus;  // none: no close-up row
  // Without a focus for kAuto: why ("no joint shows more than 2 degrees of error").
  std::string no_focus_reason;
};

// The focus for `request`: none for kNone; for kAuto the first of `candidates` (VisibleErrorTally::
// ranked of the first method over the full view) that covers at least kMinFocusShare of
// `figure_pixels` (the full view's pixels that hit the character) and has a visible error, else
// none (with the reason); for kJoint
// that joint, seen or not. `methods`: the compared methods (their statistics over the joint's
// visible vertices). Flat-shaded parts are left out, as in the error statistics: every method
// gives their face normal. `posed` must hold exact's normals and each method's; `camera` is the
// full view's, of width x height pixels.
FocusChoice choose_focus(const PreparedCharacter& prepared, const PosedCharacter& posed,
                         const VisibleVertices& visible, std::vector<JointVisibleError> candidates,
                         const FocusRequest& request, std::span<const NormalMethod> methods,
                         double figure_pixels, const Camera& camera, int width, int height);

}  // namespace skinray
