// The comparison still: (a) exact, then each compared method shaded, then each compared
// method's error against exact (the paper's figure 1 order), traced once and shaded from the
// same hits. Used by `skinray compare` and by `skinray turntable --compare`.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "renderer/compare_layout.h"
#include "renderer/frame_renderer.h"

namespace skinray {

struct ErrorPanelStats {
  NormalMethod method;
  double max_deg = 0.0, mean_deg = 0.0;  // over hit samples
};

struct CompareStill {
  CompareLayout layout;
  std::vector<ErrorPanelStats> errors;  // one per compared method, in panel order
  double trace_seconds = 0.0, shade_seconds = 0.0, layout_seconds = 0.0;
};

// The methods compared against exact by default: eq2, eq3.
std::vector<NormalMethod> default_compared_methods();

// `compared`: methods other than exact (exact is dropped if listed), in panel order; `posed` must
// hold exact's normals and each compared method's. `title`: the line above the panels.
CompareStill render_compare_still(const RayScene& scene, const PosedCharacter& posed,
                                  const FrameView& view, std::span<const NormalMethod> compared,
                                  const std::string& title, const RenderSettings& settings);

// How many panels render_compare_still lays out for `compared`: exact, then each method shaded
// and its error.
int compare_panel_count(std::span<const NormalMethod> compared);

}  // namespace skinray
