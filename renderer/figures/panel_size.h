// The panel size that lets the figure fill its panel: the shape of the posed bounds as the
// camera sees them, at a fixed pixel count. Used when the command line has no --size.
#pragma once

#include <cstddef>
#include <span>

#include "renderer/tracing/render_settings.h"
#include "scenes/camera.h"
#include "skinning/base/bounds.h"

namespace skinray {

struct PanelSize {
  int width = 640, height = 480;
};

// About 640 x 480 pixels whatever the shape.
inline constexpr int kAutoPanelPixels = 640 * 480;
// The widest and the tallest shape an automatic panel takes (a lying or a very thin figure
// still gets a usable panel).
inline constexpr double kMinPanelAspect = 9.0 / 16.0, kMaxPanelAspect = 16.0 / 9.0;

// The width / height of `bounds` seen along the framing's camera direction: its eight corners
// projected on the camera's right and up axes (the larger extent over `azimuths_deg` for a
// turntable, each azimuth replacing framing.azimuth_deg; empty: framing.azimuth_deg alone),
// clamped to [kMinPanelAspect, kMaxPanelAspect]. 1 for empty or flat bounds.
double projected_aspect(const Bounds& bounds, const CameraFraming& framing,
                        std::span<const float> azimuths_deg = {});

// A panel of that aspect with about `pixels` pixels, both sides even (video encoders need
// it) and at least 2.
PanelSize auto_panel_size(const Bounds& bounds, const CameraFraming& framing,
                          std::span<const float> azimuths_deg = {}, int pixels = kAutoPanelPixels);

// The most pixels auto_panel_size gives for kAutoPanelPixels at any aspect (the rounding of each
// side to an even number adds at most one pixel to it): what the output's memory is checked
// for before the figure's shape is known.
std::size_t max_auto_panel_pixels();

// `settings` at auto_panel_size(bounds, settings.framing, azimuths_deg) when settings.auto_size,
// else unchanged: the size of every automatic panel (a still, a turntable).
RenderSettings sized_settings(const RenderSettings& settings, const Bounds& bounds,
                              std::span<const float> azimuths_deg = {});

}  // namespace skinray
