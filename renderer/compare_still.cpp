#include "renderer/compare_still.h"
#include "skinning/timer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace skinray {

std::vector<NormalMethod> default_compared_methods() {
  return {NormalMethod::kEq2, NormalMethod::kEq3};
}

namespace {

std::string shaded_caption(char letter, NormalMethod method) {
  return std::string("(") + letter + ") " + std::string(method_name(method)) + "\n" +
         std::string(method_description(method));
}

std::string error_caption(char letter, NormalMethod method, const PanelImage& error) {
  char stats[96];
  std::snprintf(stats, sizeof stats, "max %.1f deg, mean %.2f deg", error.max_deg, error.mean_deg);
  return std::string("(") + letter + ") error of " + std::string(method_name(method)) + "\n" +
         stats;
}

std::string diff_caption(char letter, NormalMethod method, const PanelImage& diff,
                         DiffPanelStats& stats) {
  stats.method = method;
  for (float d : diff.pixel_values)
    if (!std::isnan(d))
      stats.darkest = std::min(stats.darkest, double(d)),
      stats.brightest = std::max(stats.brightest, double(d));
  char range[96];
  std::snprintf(range, sizeof range, "luminance %+.3f .. %+.3f", stats.darkest, stats.brightest);
  return std::string("(") + letter + ") " + std::string(method_name(method)) + " minus exact\n" +
         range;
}

}  // namespace

CompareStill render_compare_still(const RayScene& scene, const PosedCharacter& posed,
                                  const FrameView& view, std::span<const NormalMethod> compared,
                                  const std::string& title, const RenderSettings& settings,
                                  const CompareStillOptions& options) {
  std::vector<NormalMethod> methods;
  for (NormalMethod m : compared)
    if (m != NormalMethod::kExact) methods.push_back(m);

  // Panel order: (a) exact, the compared methods shaded, then their errors against exact.
  std::vector<PanelSpec> specs = {{PanelSpec::Kind::kShaded, NormalMethod::kExact}};
  for (NormalMethod m : methods) specs.push_back({PanelSpec::Kind::kShaded, m});
  for (NormalMethod m : methods)
    specs.push_back({PanelSpec::Kind::kError, m, NormalMethod::kExact});
  if (options.diff)
    for (NormalMethod m : methods)
      specs.push_back({PanelSpec::Kind::kDiff, m, NormalMethod::kExact});
  CompareStill still;
  const RenderedPanels rendered = render_panels(scene, posed, view, settings, specs);
  still.error_max_deg = rendered.error_max_deg;
  still.diff_max = rendered.diff_max;
  still.trace_seconds = rendered.trace_seconds;
  still.shade_seconds = rendered.shade_seconds;

  const Timer timer;
  std::vector<LayoutPanel> panels;
  char letter = 'a';
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const PanelImage& panel = rendered.panels[i];
    if (specs[i].kind == PanelSpec::Kind::kShaded) {
      panels.push_back({&panel.image, shaded_caption(letter++, specs[i].method)});
    } else if (specs[i].kind == PanelSpec::Kind::kError) {
      panels.push_back({&panel.image, error_caption(letter++, specs[i].method, panel)});
      still.errors.push_back({specs[i].method, panel.max_deg, panel.mean_deg});
    } else {
      still.diffs.emplace_back();
      panels.push_back(
          {&panel.image, diff_caption(letter++, specs[i].method, panel, still.diffs.back())});
    }
  }
  std::vector<ColorBarSpec> bars;
  static const Colormap diverging = Colormap::diverging();
  if (!methods.empty()) {
    ColorBarSpec& bar = bars.emplace_back();
    bar.max_value = float(still.error_max_deg);
    if (settings.auto_error_max) bar.label += ", automatic scale";
    if (options.diff)
      bars.push_back({.max_value = float(still.diff_max),
                      .label = "luminance minus exact's (blue darker, red brighter)",
                      .min_value = -float(still.diff_max),
                      .colormap = &diverging});
  }
  still.layout = compose_layout(panels, title, bars);
  still.layout_seconds = timer.seconds();
  return still;
}

int compare_panel_count(std::span<const NormalMethod> compared, bool diff) {
  int methods = 0;
  for (NormalMethod m : compared) methods += m != NormalMethod::kExact;
  return 1 + (diff ? 3 : 2) * methods;
}

}  // namespace skinray
