// The comparison still: (a) exact, then each compared method shaded, then each compared
// method's error against exact (the paper's figure 1 order), optionally each compared method's
// signed luminance difference to exact, traced once and shaded from the same hits; with a focus,
// a second row of the same panels re-rendered as close-ups of one joint (close_up_focus.h,
// close_up_view.h), whose region the first row marks. Used by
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

// A signed luminance difference panel: the method's Phong image minus exact's.
struct DiffPanelStats {
  NormalMethod method;
  double darkest = 0.0, brightest = 0.0;  // the most negative and most positive pixel
};

struct CompareStillOptions {
  // After the error panels, each compared method's luminance difference to exact in a
  // diverging map (Colormap::diverging) with its own symmetric scale and bar.
  bool diff = false;
  // Which joint the close-up row shows (kAuto ranks by the first compared method); none by
  // default; kAuto with nothing visible gives no close-up row.
  FocusRequest focus = {};
};

struct CompareStill {
  CompareLayout layout;
  std::vector<ErrorPanelStats> errors;  // one per compared method, in panel order (full view)
  std::vector<DiffPanelStats> diffs;    // with options.diff: one per compared method
  double error_max_deg = 0.0;           // the error panels' scale used (settings' or automatic)
  double diff_max = 0.0;                // the difference panels' scale used: -diff_max..diff_max
  // The close-up row's joint, region and errors, and its view; none without close-ups.
  std::optional<CloseUpFocus> focus;
  std::optional<FrameView> close_up;
  // Both rows; focus: choosing the joint.
  double trace_seconds = 0.0, shade_seconds = 0.0, focus_seconds = 0.0, layout_seconds = 0.0;
};

// The methods compared against exact by default: eq2, eq3.
std::vector<NormalMethod> default_compared_methods();

// `compared`: methods other than exact (exact is dropped if listed), in panel order; `posed` must
// hold exact's normals and each compared method's. `title`: the line above the panels. The
// error scale is settings.error_max_deg, or with settings.auto_error_max one automatic scale
// for all error panels (render_panels), written on the colour bar; the close-up row uses the
// full row's scales, so that one colour means one error across the still.
CompareStill render_compare_still(const RayScene& scene, const PosedCharacter& posed,
                                  const FrameView& view, std::span<const NormalMethod> compared,
                                  const std::string& title, const RenderSettings& settings,
                                  const CompareStillOptions& options = {});

// How many panels render_compare_still lays out for `compared`: exact, then each method shaded
// and its error (and with `diff` its difference); twice that with the close-up row.
int compare_panel_count(std::span<const NormalMethod> compared, bool diff = false,
                        bool close_ups = false);

}  // namespace skinray
