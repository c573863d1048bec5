// Panels side by side with captions, a title line and a labelled colour bar (the paper's
// figure 1 layout). Text by OpenImageIO's render_text with the DejaVuSans font.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/colormap.h"
#include "renderer/image.h"

namespace skinray {

struct LayoutPanel {
  const Image* image = nullptr;  // not owned; all panels the same size
  std::string caption;           // one or two lines ("\n")
};

struct ColorBarSpec {
  float max_value = 60.0f;  // the map's top, at the right end
  std::string label = "angle to exact normal (degrees)";
  float min_value = 0.0f;              // the map's bottom, at the left end
  const Colormap* colormap = nullptr;  // not owned; null: compose_layout's `colormap`
};

struct PanelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

struct CompareLayout {
  Image image;                        // linear RGB
  std::vector<PanelRect> panels;      // where each panel's picture is, in order
  PanelRect color_bar;                // the gradient itself (empty without a bar)
  std::vector<PanelRect> color_bars;  // every bar's gradient (color_bar is the first)
};

// One row of panels under `title`, each captioned below; with `bar` a colour bar with ticks
// (degrees) under the row. Throws std::invalid_argument if panels differ in size or none given.
CompareLayout compose_layout(std::span<const LayoutPanel> panels, const std::string& title,
                             const std::optional<ColorBarSpec>& bar,
                             const Colormap& colormap = Colormap());
// The same with any number of colour bars side by side under the row (ticks from min_value to
// max_value; a tick at 0 when the range spans it).
CompareLayout compose_layout(std::span<const LayoutPanel> panels, const std::string& title,
                             std::span<const ColorBarSpec> bars,
                             const Colormap& colormap = Colormap());

}  // namespace skinray
