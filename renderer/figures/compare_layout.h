// Panels side by side with captions, a title line and a labelled colour bar (the paper's
// figure 1 layout), in one row or several (compare's close-ups under the full figures). Text by
// OpenImageIO's render_text with the DejaVuSans font.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/images/colormap.h"
#include "renderer/images/image.h"

namespace skinray {

struct PanelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

struct LayoutPanel {
  const Image* image = nullptr;  // not owned; all panels of a row the same size
  std::string caption;           // one or two lines ("\n")
  // Outlined with a thin line on the picture (pixels of the panel): a close-up's region.
  std::optional<PanelRect> mark = {};
};

struct LayoutRow {
  std::vector<LayoutPanel> panels;
  std::string heading = {};  // a line above the row's pictures; empty: none
};

struct ColorBarSpec {
  float max_value = 60.0f;  // the map's top, at the right end
  std::string label = "angle to exact normal (degrees)";
  float min_value = 0.0f;              // the map's bottom, at the left end
  const Colormap* colormap = nullptr;  // not owned; null: compose_layout's `colormap`
};

struct CompareLayout {
  Image image;                        // linear RGB
  std::vector<PanelRect> panels;      // where each panel's picture is, row after row
  PanelRect color_bar;                // the first bar's gradient (empty without a bar)
  std::vector<PanelRect> color_bars;  // every bar's gradient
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

// Rows of panels, top to bottom, each under its heading and captioned below, the colour bars
// under the last; one row without a heading is the layout above. Every panel has the first's
// width; each row its own height (a close-up row its region's shape). Throws
// std::invalid_argument if panels differ in width, or in height within a row, or a row or all
// rows are empty.
CompareLayout compose_layout(std::span<const LayoutRow> rows, const std::string& title,
                             std::span<const ColorBarSpec> bars,
                             const Colormap& colormap = Colormap());

}  // namespace skinray
