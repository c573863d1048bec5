// The comparison still: (a) exact, then each compared method shaded, then each compared
// method's error against exact (the paper's figure 1 order), traced once and shaded from the
// same hits; with a focus, a second row of the same panels re-rendered as close-ups of one
// joint (close_up_focus.h, close_up_view.h), whose region the first row marks. Used by
// `skinray compare` and by `skinray turntable --compare`.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/close_up_focus.h"
#include "renderer/compare_layout.h"
#include "renderer/frame_renderer.h"

namespace skinray {

struct ErrorPanelStats {
  NormalMethod method;
  double max_deg = 0.0, mean_deg = 0.0;  // over hit samples
};

struct CompareStill {
  CompareLayout layout;
  std::vector<ErrorPanelStats> errors;  // one per compared method, in panel order (full view)
  // The close-up row's joint, region and errors, and its view; none without close-ups.
  std::optional<CloseUpFocus> focus;
  std::optional<FrameView> close_up;
  // Both rows; focus: choosing the joint.
  double trace_seconds = 0.0, shade_seconds = 0.0, focus_seconds = 0.0, layout_seconds = 0.0;
};

// The methods compared against exact by default: eq2, eq3.
std::vector<NormalMethod> default_compared_methods();

// `compared`: methods other than exact (exact is dropped if listed), in panel order; `posed` must
// hold exact's normals and each compared method's. `title`: the line above the panels.
// `focus`: which joint the close-up row shows (kAuto ranks by the first compared method), none
// by default; kAuto with nothing visible gives no close-up row.
CompareStill render_compare_still(const RayScene& scene, const PosedCharacter& posed,
                                  const FrameView& view, std::span<const NormalMethod> compared,
                                  const std::string& title, const RenderSettings& settings,
                                  const FocusRequest& focus = {});

// How many panels render_compare_still lays out for `compared`: exact, then each method shaded
// and its error; twice that with the close-up row.
int compare_panel_count(std::span<const NormalMethod> compared, bool close_ups = false);

}  // namespace skinray
