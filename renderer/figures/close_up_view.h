// The close-up of a region seen from the full view's eye: a window of the full view's field
// (Camera::window_lo, window_hi), so that every close-up pixel's ray is a ray of the full view,
// and the lights of the full view. View and light vectors at every surface point are unchanged:
// a close-up shows the full view's highlights larger, not new ones.
#pragma once

#include <optional>

#include "renderer/figures/compare_layout.h"
#include "renderer/tracing/frame_tracer.h"
#include "skinning/base/bounds.h"

namespace skinray {

// A close-up's camera and panel.
struct CloseUpFrame {
  FrameView view;             // the full view with its camera's window narrowed
  int width = 0, height = 0;  // the close-up panel's pixels
  // The window in the full view's pixel coordinates: exactly what the close-up shows; and the
  // whole pixels it covers, what the full row outlines.
  glm::vec2 window_lo{0.0f}, window_hi{0.0f};
  PanelRect mark;
};

// The close-up of what covers the pixels [lo, hi) of the full view's width x height image: that
// rectangle grown about its centre by `margin` (> 1 leaves room, as CameraFraming::margin) and
// by a fortieth of the full view's larger side on each side, no smaller than a sixteenth of it
// (a few pixels are not magnified without end) and no larger than the full view; then a panel of
// the full view's width whose height follows the rectangle's shape (from a third of the width, a
// landscape strip, up to the full view's height), the rectangle widened or heightened to the
// panel's shape (never narrowed, never beyond the full view; the panel then takes the window's
// shape) and moved inside the full view. The window is of the full camera's own window, so a
// close-up of a close-up works too.
CloseUpFrame close_up_frame(const FrameView& full, int width, int height, glm::vec2 lo,
                            glm::vec2 hi, float margin);

// The pixels of a width x height image of `camera` that the region's box covers (the bounds of
// its eight corners' projections), clipped to the image; none when a corner is behind the eye
// or the box is outside the image.
std::optional<PanelRect> region_on_image(const Camera& camera, const Bounds& region, int width,
                                         int height);

}  // namespace skinray
