#include "renderer/figures/compare_still.h"

#include "renderer/figures/close_up_view.h"
#include "renderer/tracing/visible_error.h"
#include "renderer/tracing/visible_vertices.h"
#include "skinning/base/timer.h"
#include "skinning/method_agreement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <stdexcept>

namespace skinray {

namespace {

// `label`: the method's name, or the names of the methods that agree with it ("eq3 = blended").
std::string shaded_caption(char letter, NormalMethod method, const std::string& label,
                           SkinningModel skinning = SkinningModel::kLinearBlend) {
  return std::string("(") + letter + ") " + label + "\n" +
         std::string(method_description(method, skinning));
}

// The hatched pixels of an error panel (samples over kFlippedDeg / spp), rounded.
std::size_t flipped_pixels(const PanelImage& error) {
  return std::size_t(std::llround(error.flipped_pixels));
}

// "(d) error of eq2" against exact, "(d) error of eq2 vs limit" against another reference.
// With flipped pixels, also their count: the hatched ones ("140 px flipped").
std::string error_caption(char letter, const std::string& label, NormalMethod reference,
                          const PanelImage& error, const char* suffix = "") {
  char stats[128];
  const std::size_t flipped = flipped_pixels(error);
  std::snprintf(stats, sizeof stats, "max %.1f deg, mean %.2f deg", error.max_deg, error.mean_deg);
  if (flipped > 0)
    std::snprintf(stats + std::strlen(stats), sizeof stats - std::strlen(stats), ", %zu px flipped",
                  flipped);
  return std::string("(") + letter + ") error of " + label + versus_reference(reference) + suffix +
         "\n" + stats;
}

// The close-up of an error panel: the focus joint's visible-vertex errors of its method.
std::string close_up_error_caption(char letter, const std::string& label,
                                   const FocusMethodStats& stats) {
  char line[96];
  std::snprintf(line, sizeof line, "vertices p95 %.1f, max %.1f deg", stats.vs_exact.p95_deg,
                stats.vs_exact.max_deg);
  return std::string("(") + letter + ") error of " + label + ", close-up\n" + line;
}

// "close-up: elbow, 812 visible vertices: eq2 p95 12.3 deg, max 20.1 deg; eq3 ...".
std::string close_up_heading(const CloseUpFocus& focus) {
  std::string heading = "close-up: " + focus.joint + ", " + std::to_string(focus.visible_vertices) +
                        " visible vertices";
  if (focus.visible_vertices == 0) return heading + " (not seen in the full view)";
  for (std::size_t m = 0; m < focus.methods.size(); ++m) {
    char stats[128];
    std::snprintf(stats, sizeof stats, "%s%s p95 %.1f deg, max %.1f deg", m ? "; " : ": ",
                  std::string(method_name(focus.methods[m].method)).c_str(),
                  focus.methods[m].vs_exact.p95_deg, focus.methods[m].vs_exact.max_deg);
    heading += stats;
  }
  return heading;
}

std::string diff_caption(char letter, NormalMethod method, const std::string& label,
                         const PanelImage& diff, DiffPanelStats& stats) {
  stats.method = method;
  for (float d : diff.pixel_values)
    if (!std::isnan(d))
      stats.darkest = std::min(stats.darkest, double(d)),
      stats.brightest = std::max(stats.brightest, double(d));
  char range[96];
  std::snprintf(range, sizeof range, "luminance %+.3f .. %+.3f", stats.darkest, stats.brightest);
  return std::string("(") + letter + ") " + label + " minus exact\n" + range;
}

}  // namespace

CompareStill render_compare_still(const RayScene& scene, const PosedCharacter& posed,
                                  const FrameView& view, std::span<const NormalMethod> compared,
                                  const std::string& title, const RenderSettings& settings,
                                  const CompareStillOptions& options) {
  std::vector<NormalMethod> asked;
  for (NormalMethod m : compared)
    if (m != NormalMethod::kExact) asked.push_back(m);
  CompareStill still;
  // Methods that give the same normals share one panel, named by all of them; when all agree
  // with exact there is exact's panel alone.
  std::vector<NormalMethod> with_exact = {NormalMethod::kExact};
  with_exact.insert(with_exact.end(), asked.begin(), asked.end());
  if (options.merge_agreeing) {
    still.agreeing = agreeing_methods(scene.prepared(), posed, with_exact);
  } else {
    for (NormalMethod m : with_exact) still.agreeing.push_back({m});
  }
  still.rigid_skin = rigid_skin(scene.prepared());
  const std::vector<LabelledMethod> panels = one_per_group(with_exact, still.agreeing);
  std::vector<NormalMethod> methods;  // one per group, exact's group left out (its panel is (a))
  for (const LabelledMethod& panel : panels)
    if (panel.method != NormalMethod::kExact) methods.push_back(panel.method);
  const auto names_of = [&](NormalMethod m) {
    for (const LabelledMethod& panel : panels)
      if (panel.method == m) return panel.label;
    return std::string(method_name(m));
  };
  still.agreement_note = agreement_note(still.agreeing, still.rigid_skin);

  // Panel order: (a) exact, the compared methods shaded, then their errors against the
  // reference (exact's too when the reference is another).
  const NormalMethod reference = options.reference;
  std::vector<PanelSpec> specs = {{PanelSpec::Kind::kShaded, NormalMethod::kExact}};
  for (NormalMethod m : methods) specs.push_back({PanelSpec::Kind::kShaded, m});
  if (reference != NormalMethod::kExact)
    specs.push_back({PanelSpec::Kind::kError, NormalMethod::kExact, reference});
  for (NormalMethod m : methods) specs.push_back({PanelSpec::Kind::kError, m, reference});
  if (options.diff)
    for (NormalMethod m : methods)
      specs.push_back({PanelSpec::Kind::kDiff, m, NormalMethod::kExact});
  // With a focus, the full view's hits also say which vertices it sees and how much error of
  // the first compared method each joint puts on screen.
  std::optional<VisibleVertices> visible;
  std::optional<VisibleErrorTally> tally;
  // Every visible method's own tally (std::deque: a tally holds a mutex and does not move).
  std::deque<VisibleErrorTally> visible_tallies;
  for (NormalMethod m : options.visible_methods) visible_tallies.emplace_back(scene, posed, m);
  // Nothing differs from exact: the agreement note says why there is no close-up.
  if (options.focus.kind != FocusRequest::Kind::kNone && methods.empty())
    still.no_focus_reason =
        still.agreement_note.empty() ? "no close-up: nothing differs from exact" : "";
  if (options.focus.kind != FocusRequest::Kind::kNone && !methods.empty()) {
    visible.emplace(scene.prepared());
    tally.emplace(scene, posed, methods.front());
  }
  TileHitsObserver observe;
  if (visible || !visible_tallies.empty())
    observe = [&visible, &tally, &visible_tallies](const FrameHits& hits) {
      if (visible) visible->add(hits), tally->add(hits);
      for (VisibleErrorTally& each : visible_tallies) each.add(hits);
    };
  const RenderedPanels rendered = render_panels(scene, posed, view, settings, specs, observe);
  still.error_max_deg = rendered.error_max_deg;
  still.diff_max = rendered.diff_max;
  still.tone = rendered.tone;
  still.trace_seconds = rendered.trace_seconds;
  still.shade_seconds = rendered.shade_seconds;
  still.hit_samples = rendered.hit_samples;
  for (std::size_t m = 0; m < visible_tallies.size(); ++m) {
    MethodVisibleError& seen = still.visible.emplace_back();
    seen.method = options.visible_methods[m];
    for (const JointVisibleError& joint : visible_tallies[m].ranked()) seen.total.merge(joint);
    seen.total.node = -1;
  }

  // The close-up row: the same panels through a window of the full view, at the region.
  RenderedPanels close_ups;
  std::optional<PanelRect> mark;
  if (visible) {
    const Timer focus_timer;
    FocusChoice choice =
        choose_focus(scene.prepared(), posed, *visible, tally->ranked(), options.focus, methods,
                     double(rendered.hit_samples) / double(settings.spp), view.camera,
                     settings.width, settings.height);
    still.candidates = std::move(choice.candidates);
    still.focus = std::move(choice.focus);
    still.no_focus_reason = std::move(choice.no_focus_reason);
    still.focus_seconds = focus_timer.seconds();
  }
  if (still.focus) {
    const CloseUpFrame frame =
        close_up_frame(view, settings.width, settings.height, still.focus->screen_lo,
                       still.focus->screen_hi, settings.framing.margin);
    still.close_up = frame.view;
    mark = frame.mark;
    // The full row's scales: one colour is one error (or difference) across the still.
    RenderSettings close_up_settings = settings;
    close_up_settings.width = frame.width;
    close_up_settings.height = frame.height;
    close_up_settings.auto_error_max = false;
    close_up_settings.error_max_deg = float(still.error_max_deg);
    close_up_settings.diff_max = float(still.diff_max);
    close_ups = render_panels(scene, posed, *still.close_up, close_up_settings, specs);
    still.trace_seconds += close_ups.trace_seconds;
    still.shade_seconds += close_ups.shade_seconds;
  }

  const Timer timer;
  std::vector<LayoutRow> rows(still.focus ? 2 : 1);
  rows[0].heading = still.agreement_note;
  if (!still.no_focus_reason.empty())
    rows[0].heading += (rows[0].heading.empty() ? "" : "; ") + still.no_focus_reason;
  char letter = 'a';
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const PanelImage& panel = rendered.panels[i];
    if (specs[i].kind == PanelSpec::Kind::kShaded) {
      rows[0].panels.push_back(
          {&panel.image,
           shaded_caption(letter++, specs[i].method, names_of(specs[i].method), options.skinning),
           mark});
    } else if (specs[i].kind == PanelSpec::Kind::kError) {
      rows[0].panels.push_back(
          {&panel.image, error_caption(letter++, names_of(specs[i].method), reference, panel),
           mark});
      still.errors.push_back(
          {specs[i].method, panel.max_deg, panel.mean_deg, reference, flipped_pixels(panel)});
    } else {
      still.diffs.emplace_back();
      rows[0].panels.push_back({&panel.image,
                                diff_caption(letter++, specs[i].method, names_of(specs[i].method),
                                             panel, still.diffs.back()),
                                mark});
    }
  }
  if (still.focus) {
    rows[1].heading = close_up_heading(*still.focus);
    std::size_t error_panel = 0;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const PanelImage& panel = close_ups.panels[i];
      if (specs[i].kind == PanelSpec::Kind::kShaded) {
        rows[1].panels.push_back(
            {&panel.image, shaded_caption(letter++, specs[i].method, names_of(specs[i].method),
                                          options.skinning)});
      } else if (specs[i].kind == PanelSpec::Kind::kError && reference != NormalMethod::kExact) {
        rows[1].panels.push_back({&panel.image, error_caption(letter++, names_of(specs[i].method),
                                                              reference, panel, ", close-up")});
      } else if (specs[i].kind == PanelSpec::Kind::kError) {
        rows[1].panels.push_back(
            {&panel.image, close_up_error_caption(letter++, names_of(specs[i].method),
                                                  still.focus->methods[error_panel++])});
      } else {
        DiffPanelStats close_up_diff;
        rows[1].panels.push_back(
            {&panel.image, diff_caption(letter++, specs[i].method, names_of(specs[i].method), panel,
                                        close_up_diff)});
      }
    }
  }
  std::vector<ColorBarSpec> bars;
  const Colormap diverging = Colormap::diverging();
  if (!methods.empty() || reference != NormalMethod::kExact) {
    ColorBarSpec& bar = bars.emplace_back();
    bar.max_value = float(still.error_max_deg);
    bar.label = error_bar_label(reference);
    if (settings.auto_error_max) bar.label += ", automatic scale";
    if (options.diff)
      bars.push_back({.max_value = float(still.diff_max),
                      .label = "luminance minus exact's (blue darker, red brighter)",
                      .min_value = -float(still.diff_max),
                      .colormap = &diverging});
  }
  still.layout = compose_layout(std::span<const LayoutRow>(rows), title, bars);
  still.layout_seconds = timer.seconds();
  return still;
}

int compare_error_panel_count(std::span<const NormalMethod> compared, NormalMethod reference) {
  int methods = 0;
  for (NormalMethod m : compared) methods += m != NormalMethod::kExact;
  return methods + (reference == NormalMethod::kExact ? 0 : 1);
}

int compare_panel_count(std::span<const NormalMethod> compared, bool diff, bool close_ups,
                        NormalMethod reference) {
  const int errors = compare_error_panel_count(compared, reference);
  const int methods = compare_error_panel_count(compared);  // shaded (and difference) panels
  return (1 + errors + (diff ? 2 : 1) * methods) * (close_ups ? 2 : 1);
}

std::string versus_reference(NormalMethod reference) {
  return reference == NormalMethod::kExact ? "" : " vs " + std::string(method_name(reference));
}

std::string error_bar_label(NormalMethod reference) {
  if (reference == NormalMethod::kExact) return ColorBarSpec{}.label;
  return "angle to the " + std::string(method_name(reference)) + " normal (degrees)";
}

CompareLayout error_view_layout(const PanelImage& panel, NormalMethod method,
                                NormalMethod reference, const std::string& title,
                                double error_max_deg, bool automatic_scale) {
  char caption[160];
  std::snprintf(caption, sizeof caption, "error of %s%s\nmax %.1f deg, mean %.2f deg",
                std::string(method_name(method)).c_str(), versus_reference(reference).c_str(),
                panel.max_deg, panel.mean_deg);
  const LayoutPanel layout_panel{&panel.image, caption};
  ColorBarSpec bar{.max_value = float(error_max_deg), .label = error_bar_label(reference)};
  if (automatic_scale) bar.label += ", automatic scale";
  return compose_layout(std::span(&layout_panel, 1), title, bar);
}

SkinningCompareStill render_skinning_compare_still(std::span<const SkinningRowInput> rows,
                                                   const FrameView& view, const std::string& title,
                                                   const RenderSettings& settings) {
  if (rows.empty()) throw std::invalid_argument("render_skinning_compare_still: no rows");
  SkinningCompareStill still;
  std::vector<RenderedPanels> rendered(rows.size());
  std::vector<std::array<PanelSpec, 3>> specs(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const NormalMethod engine = engine_method(rows[r].skinning);
    specs[r] = {PanelSpec{PanelSpec::Kind::kShaded, NormalMethod::kExact},
                PanelSpec{PanelSpec::Kind::kShaded, engine},
                PanelSpec{PanelSpec::Kind::kError, engine, NormalMethod::kExact}};
    rendered[r] = render_panels(*rows[r].scene, *rows[r].posed, view, settings, specs[r]);
    still.error_max_deg = std::max(still.error_max_deg, rendered[r].error_max_deg);
    if (r == 0) still.hit_samples = rendered[r].hit_samples, still.tone = rendered[r].tone;
    still.trace_seconds += rendered[r].trace_seconds;
    still.shade_seconds += rendered[r].shade_seconds;
  }
  // One colour is one error across the rows: a row whose own automatic scale is smaller is
  // shaded again at the largest.
  if (settings.auto_error_max) {
    RenderSettings fixed = settings;
    fixed.auto_error_max = false;
    fixed.error_max_deg = float(still.error_max_deg);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (rendered[r].error_max_deg == still.error_max_deg) continue;
      rendered[r] = render_panels(*rows[r].scene, *rows[r].posed, view, fixed, specs[r]);
      still.trace_seconds += rendered[r].trace_seconds;
      still.shade_seconds += rendered[r].shade_seconds;
    }
  }

  const Timer timer;
  std::vector<LayoutRow> layout_rows(rows.size());
  char letter = 'a';
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const SkinningModel skinning = rows[r].skinning;
    layout_rows[r].heading =
        std::string(skinning_name(skinning)) + ": " + std::string(skinning_description(skinning));
    const std::vector<PanelImage>& panels = rendered[r].panels;
    layout_rows[r].panels.push_back(
        {&panels[0].image, shaded_caption(letter++, NormalMethod::kExact, "exact", skinning)});
    layout_rows[r].panels.push_back(
        {&panels[1].image, shaded_caption(letter++, specs[r][1].method,
                                          std::string(method_name(specs[r][1].method)), skinning)});
    layout_rows[r].panels.push_back(
        {&panels[2].image, error_caption(letter++, std::string(method_name(specs[r][2].method)),
                                         NormalMethod::kExact, panels[2])});
    still.errors.push_back({specs[r][2].method, panels[2].max_deg, panels[2].mean_deg,
                            NormalMethod::kExact, flipped_pixels(panels[2])});
  }
  ColorBarSpec bar{.max_value = float(still.error_max_deg),
                   .label = "angle to the model's exact normal (degrees)"};
  if (settings.auto_error_max) bar.label += ", automatic scale";
  still.layout = compose_layout(std::span<const LayoutRow>(layout_rows), title,
                                std::span<const ColorBarSpec>(&bar, 1));
  still.layout_seconds = timer.seconds();
  return still;
}

}  // namespace skinray
