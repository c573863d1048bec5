// The close-up of a region seen from the full view's eye: the camera stays where it is and turns
// to the region's centre with a narrower field of view; the lights stay those of the full view.
// View and light vectors at every surface point are unchanged, so a close-up shows the full
// view's highlights larger, not new ones.
#pragma once

#include <optional>

#include "renderer/figures/compare_layout.h"
#include "renderer/tracing/frame_tracer.h"
#include "skinning/base/bounds.h"

namespace skinray {

// `full`'s camera position, aspect and lights; forward to region.center(); the vertical field
// of view the smallest that holds the region's box shrunk by `margin` (> 1 leaves room, as
// CameraFraming::margin), never wider than full's (nor when the eye is inside the box).
FrameView close_up_view(const FrameView& full, const Bounds& region, float margin);

// The pixels of a width x height image of `camera` that the region's box covers (the bounds of
// its eight corners' projections), clipped to the image; none when a corner is behind the eye
// or the box is outside the image.
std::optional<PanelRect> region_on_image(const Camera& camera, const Bounds& region, int width,
                                         int height);

}  // namespace skinray
