// The comparison still: (a) exact, then each compared method shaded, then each compared
// method's error against exact (the paper's figure 1 order), optionally each compared method's
// signed luminance difference to exact, traced once and shaded from the same hits; with a focus,
// a second row of the same panels re-rendered through a window of the full view on one joint
// (close_up_focus.h, close_up_view.h), which the first row outlines. Methods that give the same
// normals share a panel. Used by
// `skinray compare` and by `skinray turntable --compare`.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/figures/close_up_focus.h"
#include "renderer/figures/compare_layout.h"
#include "renderer/tracing/frame_renderer.h"
#include "skinning/normal_methods.h"

namespace skinray {

struct ErrorPanelStats {
  NormalMethod method;
  double max_deg = 0.0, mean_deg = 0.0;           // over hit samples
  NormalMethod reference = NormalMethod::kExact;  // what the angle is measured against
  std::size_t pixels_over_90 = 0;                 // flipped: hatched in the panel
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
  // The model `posed` was posed by: names exact's description in the captions.
  SkinningModel skinning = SkinningModel::kLinearBlend;
  // What the error panels measure against. Another than exact (kRecomputed, kLimit: `posed`
  // must hold its normals) adds exact's own error panel before the compared methods'; the
  // difference panels and the focus stay relative to exact.
  NormalMethod reference = NormalMethod::kExact;
  // Methods that give the same normals share one panel (CompareStill::agreeing); false keeps a
  // panel per method, for frames that must all have one layout (a turntable's).
  bool merge_agreeing = true;
  // Methods (besides the panels') whose visible error over the full view is tallied too, from the
  // same traced hits (CompareStill::visible): a report's shares of the visible surface.
  std::vector<NormalMethod> visible_methods = {};
};

// One method's error over every pixel of the full view that hits a smooth (not flat-shaded) part
// of the character: the visible surface. `total.node` is -1; its pixels are the visible surface
// in pixels, its pixels_over_5/15/90 the pixels more than 5, 15 and 90 degrees from exact.
struct MethodVisibleError {
  NormalMethod method = NormalMethod::kEq2;
  JointVisibleError total;
};

struct CompareStill {
  CompareLayout layout;
  // One per error panel, in panel order (full view): exact's first when the reference is not
  // exact, then each compared method's.
  std::vector<ErrorPanelStats> errors;
  std::vector<DiffPanelStats> diffs;  // with options.diff: one per compared method
  double error_max_deg = 0.0;         // the error panels' scale used (settings' or automatic)
  double diff_max = 0.0;              // the difference panels' scale used: -diff_max..diff_max
  std::optional<ToneCurve> tone;      // the shaded panels' display curve (RenderedPanels::tone)
  // With a focus asked for: every joint the full view sees, the largest visible error of the
  // first compared method first (FocusChoice::candidates).
  std::vector<JointVisibleError> candidates;
  // One per CompareStillOptions::visible_methods, in that order.
  std::vector<MethodVisibleError> visible;
  // The close-up row's joint, region and errors, and its view; none without close-ups.
  std::optional<CloseUpFocus> focus;
  std::optional<FrameView> close_up;
  std::string no_focus_reason;  // kAuto without a focus: why (also the still's first heading)
  // Exact and the compared methods in groups that give the same normals (agreeing_methods);
  // each group has one panel, named by all its methods. rigid_skin(): every vertex on one
  // joint. agreement_note: what the still says of them (skinning/method_agreement.h).
  std::vector<std::vector<NormalMethod>> agreeing;
  bool rigid_skin = false;
  std::string agreement_note;
  // Both rows; focus: choosing the joint.
  double trace_seconds = 0.0, shade_seconds = 0.0, focus_seconds = 0.0, layout_seconds = 0.0;
  std::size_t hit_samples = 0;  // of the full view (RenderedPanels::hit_samples)
};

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
// and its error (and with `diff` its difference), and exact's error against a `reference` other
// than exact; twice that with the close-up row.
int compare_panel_count(std::span<const NormalMethod> compared, bool diff = false,
                        bool close_ups = false, NormalMethod reference = NormalMethod::kExact);
// Its error panels in one row: one per compared method, and exact's against another reference.
int compare_error_panel_count(std::span<const NormalMethod> compared,
                              NormalMethod reference = NormalMethod::kExact);

// What an error panel's caption adds for its reference: "" against exact, " vs limit" otherwise.
std::string versus_reference(NormalMethod reference);
// The error colour bar's label: ColorBarSpec's ("angle to exact normal (degrees)") against
// exact, "angle to the limit normal (degrees)" otherwise.
std::string error_bar_label(NormalMethod reference);

// `render --view error`'s image: the error panel of `method` against `reference` under `title`,
// captioned "error of eq2" and its max and mean, with a colour bar of 0..error_max_deg below
// (labelled "automatic scale" when it was chosen from the errors): the map is only readable
// with its scale.
CompareLayout error_view_layout(const PanelImage& panel, NormalMethod method,
                                NormalMethod reference, const std::string& title,
                                double error_max_deg, bool automatic_scale);

// --- One row per skinning model (compare --skinning lbs,dqs) ---------------------------------

// One skinning model's pose of the character: `posed` must hold exact's normals and
// engine_method(skinning)'s; `scene` is its ray scene.
struct SkinningRowInput {
  SkinningModel skinning = SkinningModel::kLinearBlend;
  const RayScene* scene = nullptr;        // not owned
  const PosedCharacter* posed = nullptr;  // not owned
};

struct SkinningCompareStill {
  CompareLayout layout;
  // Per row (in the order given): the engine method's error panel against that model's exact.
  std::vector<ErrorPanelStats> errors;
  double error_max_deg = 0.0;     // one scale for every row (settings', or automatic)
  std::optional<ToneCurve> tone;  // the shaded panels' display curve, one for every row
  double trace_seconds = 0.0, shade_seconds = 0.0, layout_seconds = 0.0;
  std::size_t hit_samples = 0;  // of the first row (every row is the same view)
};

// A row per model, top to bottom, under the heading "lbs: linear blend skinning": (a) its exact
// normal shaded, (b) its engine method (engine_method(): LBS blended, DQS rotation) shaded, (c)
// that method's angle error to the model's exact, all from `view` (the same camera for every
// row, so that the rows show the shapes' differences: DQS keeps the volume LBS loses). No
// close-up row. With settings.auto_error_max one automatic scale for all rows: the largest of
// the rows' automatic scales (a row with a smaller one is shaded again at it). Throws
// std::invalid_argument without rows.
SkinningCompareStill render_skinning_compare_still(std::span<const SkinningRowInput> rows,
                                                   const FrameView& view, const std::string& title,
                                                   const RenderSettings& settings);

// Panels render_skinning_compare_still lays out for `rows` rows (3 each).
inline int skinning_compare_panel_count(int rows) {
  return 3 * rows;
}

}  // namespace skinray
