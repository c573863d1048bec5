#include "renderer/figures/close_up_thumbnail.h"

#include <algorithm>
#include <cmath>

#include "renderer/figures/close_up_focus.h"
#include "renderer/figures/close_up_view.h"
#include "renderer/tracing/frame_renderer.h"

namespace skinray {

std::vector<JointVisibleError> best_focus_candidates(std::span<const JointVisibleError> candidates,
                                                     double figure_pixels, std::size_t count) {
  std::vector<JointVisibleError> best;
  for (const JointVisibleError& joint : candidates)
    if (best.size() < count && can_be_focus(joint, figure_pixels)) best.push_back(joint);
  return best;
}

CompareLayout close_up_thumbnail(const RayScene& scene, const PosedCharacter& posed,
                                 const FrameView& full_view, const RenderSettings& settings,
                                 const JointVisibleError& joint, NormalMethod method,
                                 double error_max_deg, int panel_width, const std::string& title) {
  const CloseUpFrame frame = close_up_frame(full_view, settings.width, settings.height, joint.lo,
                                            joint.hi, settings.framing.margin);
  RenderSettings small = settings;
  small.width = std::max(1, panel_width);
  small.height = std::max(1, int(std::lround(double(frame.height) * small.width / frame.width)));
  small.auto_size = false;
  small.auto_error_max = false;  // the full still's scale: one colour is one error
  small.error_max_deg = float(error_max_deg);
  const PanelSpec specs[] = {{PanelSpec::Kind::kShaded, NormalMethod::kExact},
                             {PanelSpec::Kind::kError, method, NormalMethod::kExact}};
  const RenderedPanels rendered = render_panels(scene, posed, frame.view, small, specs);
  const std::string name(method_name(method));
  const LayoutPanel panels[] = {{&rendered.panels[0].image, "exact"},
                                {&rendered.panels[1].image, "error of " + name}};
  return compose_layout(std::span<const LayoutPanel>(panels), title,
                        ColorBarSpec{.max_value = float(error_max_deg)});
}

}  // namespace skinray
