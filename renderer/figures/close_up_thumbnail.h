// A small close-up of one joint of a still (a report's thumbnails of its worst regions): exact
// shaded beside one method's error, through close_up_frame's window of the full view, so every
// pixel's ray is a ray of the full view, at the full still's error scale.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "renderer/figures/compare_layout.h"
#include "renderer/tracing/frame_tracer.h"
#include "renderer/tracing/ray_scene.h"
#include "renderer/tracing/render_settings.h"
#include "renderer/tracing/visible_error.h"

namespace skinray {

// The first `count` of `candidates` (ranked, CompareStill::candidates) that kAuto could choose
// (can_be_focus of `figure_pixels`): the best-ranked focus candidates, the still's own first.
std::vector<JointVisibleError> best_focus_candidates(std::span<const JointVisibleError> candidates,
                                                     double figure_pixels, std::size_t count);

// The close-up of `joint`'s pixels in the full view (`settings`: the full view's, its width and
// height) as two panels `panel_width` wide: exact shaded and `method`'s error against exact on
// the scale 0..error_max_deg, captioned, under `title`.
CompareLayout close_up_thumbnail(const RayScene& scene, const PosedCharacter& posed,
                                 const FrameView& full_view, const RenderSettings& settings,
                                 const JointVisibleError& joint, NormalMethod method,
                                 double error_max_deg, int panel_width, const std::string& title);

}  // namespace skinray
