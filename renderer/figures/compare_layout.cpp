#include "renderer/figures/compare_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "renderer/images/image_library.h"

namespace skinray {

namespace {

const glm::vec3 kCanvas(0.012f, 0.012f, 0.014f);  // linear; text is white on it

// Tick step giving 3..6 ticks over `range`: 1, 2, 2.5 or 5 times a power of ten, preferring one
// that divides the range, so that its end (an automatic scale's top) is labelled.
float tick_step(float range) {
  const float raw = range / 4.0f;
  const float power = std::pow(10.0f, std::floor(std::log10(raw)));
  std::optional<float> first;
  for (float m : {1.0f, 2.0f, 2.5f, 5.0f, 10.0f}) {
    const float step = m * power;
    if (step < raw || step > 2.0f * raw) continue;
    if (!first) first = step;
    const float ticks = range / step;
    if (std::abs(ticks - std::round(ticks)) < 1e-3f) return step;
  }
  return first ? *first : 10.0f * power;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int text_width(const std::string& text, int size) {
  const int width = image_library().text_width(text, size);
  return width >= 0 ? width : int(text.size()) * size / 2;
}

// Draws into an Image (text by the image module, on the pixels themselves: no copies).
class Canvas {
 public:
  explicit Canvas(Image& image) : image_(image) {}

  void paste(const Image& source, int x0, int y0) {
    for (int y = 0; y < source.height; ++y)
      std::memcpy(&image_.at(x0, y0 + y), &source.at(0, y), sizeof(glm::vec3) * source.width);
  }
  // One line; `top` is the top of the line box, `x` its left, centre or right by `align`.
  void line(int x, int top, const std::string& text, int size, TextAlign align) {
    if (text.empty()) return;
    const int ascent = int(std::lround(size * 0.93));  // DejaVu Sans: ascender 0.93 em
    image_library().draw_text(&image_.pixels.data()->x, image_.width, image_.height, x,
                              top + ascent, text, size, align);
  }
  void fill(int x0, int y0, int x1, int y1, glm::vec3 c) {
    for (int y = std::max(0, y0); y < std::min(image_.height, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(image_.width, x1); ++x) image_.at(x, y) = c;
  }

 private:
  Image& image_;
};

}  // namespace

CompareLayout compose_layout(std::span<const LayoutPanel> panels, const std::string& title,
                             std::span<const ColorBarSpec> bars, const Colormap& colormap) {
  const LayoutRow row{std::vector<LayoutPanel>(panels.begin(), panels.end())};
  return compose_layout(std::span(&row, 1), title, bars, colormap);
}

namespace {

// The largest size up to `size`, and at least 7, at which `text` fits in `room` pixels: measured,
// since glyph widths do not scale exactly with the size.
int fitting_font(const std::string& text, int size, int room) {
  while (size > 7 && text_width(text, size) > room) --size;
  return size;
}

}  // namespace

CompareLayout compose_layout(std::span<const LayoutRow> rows, const std::string& title,
                             std::span<const ColorBarSpec> bars, const Colormap& colormap) {
  if (rows.empty()) throw std::invalid_argument("compose_layout: no panels");
  for (const LayoutRow& row : rows)
    if (row.panels.empty()) throw std::invalid_argument("compose_layout: no panels");
  // One width for every panel, so that the rows' columns line up; one height per row (a
  // close-up row takes its region's shape). The text is sized by the first row.
  const int w = rows[0].panels[0].image->width, h = rows[0].panels[0].image->height;
  int n = 0;  // panels of the widest row
  std::vector<int> row_height;
  for (const LayoutRow& row : rows) {
    n = std::max(n, int(row.panels.size()));
    row_height.push_back(row.panels[0].image->height);
    for (const LayoutPanel& panel : row.panels)
      if (panel.image->width != w || panel.image->height != row_height.back())
        throw std::invalid_argument("compose_layout: panels differ in size");
  }

  const int gap = std::max(4, w / 40);
  const int font = std::clamp(h / 18, 9, 22);
  // A narrow still (a single panel) widens to hold its title and headings at three quarters of
  // their size, up to three times its panels' width, rather than shrink them illegibly.
  const int panels_width = n * w + (n + 1) * gap;
  int text_needed = text_width(title, int(std::lround(font * 1.15 * 0.75)));
  for (const LayoutRow& row : rows)
    if (!row.heading.empty())
      text_needed = std::max(text_needed, text_width(row.heading, font * 3 / 4));
  const int width = std::max(panels_width, std::min(3 * panels_width, text_needed + 2 * gap));
  // Captions shrink to fit their panel, headings to fit the width; one size for all rows.
  int caption_font = font, heading_font = font;
  std::vector<std::vector<std::vector<std::string>>> captions;  // per row, per panel, lines
  std::vector<std::size_t> caption_lines;                       // per row
  for (const LayoutRow& row : rows) {
    captions.emplace_back();
    caption_lines.push_back(1);
    for (const LayoutPanel& panel : row.panels) {
      captions.back().push_back(lines_of(panel.caption));
      caption_lines.back() = std::max(caption_lines.back(), captions.back().back().size());
      for (const std::string& line : captions.back().back()) {
        const int line_width = text_width(line, font);
        if (line_width > w - 4)
          caption_font = std::min(caption_font, std::max(7, font * (w - 4) / line_width));
      }
    }
    if (!row.heading.empty())
      heading_font = std::min(heading_font, fitting_font(row.heading, font, width - 2 * gap));
  }
  const int line_height = int(std::lround(caption_font * 1.25));
  // The title shrinks to fit the width too (a one-panel still is narrow).
  const int title_font = fitting_font(title, int(std::lround(font * 1.15)), width - 2 * gap);
  const int title_band = int(std::lround(font * 1.15)) * 2;  // the same whatever the title
  const int heading_band = int(std::lround(heading_font * 1.8));
  auto caption_band = [&](std::size_t r) {
    return font / 2 + int(caption_lines[r]) * line_height + font / 2;
  };
  const int bar_band = bars.empty() ? 0 : font * 4;
  int height = title_band + bar_band;
  for (std::size_t r = 0; r < rows.size(); ++r)
    height += (rows[r].heading.empty() ? 0 : heading_band) + row_height[r] + caption_band(r);

  CompareLayout layout;
  layout.image = Image(width, height, kCanvas);
  Canvas canvas(layout.image);
  canvas.line(gap, title_font / 2, title, title_font, TextAlign::kLeft);
  // Marks: thin enough not to hide the surface next to them, bright against both the shaded
  // panels and viridis.
  const int mark_width = std::max(1, w / 320);
  const glm::vec3 mark_color(1.0f, 0.25f, 0.04f);
  int top = title_band;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (!rows[r].heading.empty()) {
      canvas.line(gap, top + (heading_band - heading_font) / 2, rows[r].heading, heading_font,
                  TextAlign::kLeft);
      top += heading_band;
    }
    const int h_row = row_height[r];
    for (std::size_t i = 0; i < rows[r].panels.size(); ++i) {
      const LayoutPanel& panel = rows[r].panels[i];
      const PanelRect rect{gap + int(i) * (w + gap), top, w, h_row};
      canvas.paste(*panel.image, rect.x, rect.y);
      if (panel.mark) {
        // The outline inside the mark's rectangle, clipped to the picture.
        const int x0 = std::max(0, panel.mark->x), y0 = std::max(0, panel.mark->y);
        const int x1 = std::min(w, panel.mark->x + panel.mark->width);
        const int y1 = std::min(h_row, panel.mark->y + panel.mark->height);
        if (x0 < x1 && y0 < y1) {
          const int t = mark_width;
          canvas.fill(rect.x + x0, rect.y + y0, rect.x + x1, rect.y + std::min(y1, y0 + t),
                      mark_color);
          canvas.fill(rect.x + x0, rect.y + std::max(y0, y1 - t), rect.x + x1, rect.y + y1,
                      mark_color);
          canvas.fill(rect.x + x0, rect.y + y0, rect.x + std::min(x1, x0 + t), rect.y + y1,
                      mark_color);
          canvas.fill(rect.x + std::max(x0, x1 - t), rect.y + y0, rect.x + x1, rect.y + y1,
                      mark_color);
        }
      }
      for (std::size_t k = 0; k < captions[r][i].size(); ++k)
        canvas.line(rect.x + w / 2, rect.y + h_row + font / 2 + int(k) * line_height,
                    captions[r][i][k], caption_font, TextAlign::kCenter);
      layout.panels.push_back(rect);
    }
    top += h_row + caption_band(r);
  }

  // Each bar in its own share of the width, centred there.
  const int slot_width = bars.empty() ? 0 : width / int(bars.size());
  for (std::size_t b = 0; b < bars.size(); ++b) {
    const ColorBarSpec& bar = bars[b];
    const Colormap& map = bar.colormap ? *bar.colormap : colormap;
    const int slot_x = int(b) * slot_width;
    const int bar_width = std::max(8, std::min(slot_width - 2 * gap, std::max(2 * w, 200)));
    const int label_font = std::max(7, font * 4 / 5);
    const PanelRect rect{slot_x + (slot_width - bar_width) / 2, top, bar_width, font};
    layout.color_bars.push_back(rect);
    for (int x = 0; x < rect.width; ++x)
      canvas.fill(rect.x + x, rect.y, rect.x + x + 1, rect.y + rect.height,
                  map(float(x) / float(std::max(1, rect.width - 1))));
    const float min_value = bar.min_value;
    const float max_value = bar.max_value > min_value ? bar.max_value : min_value + 1.0f;
    const float range = max_value - min_value;
    const float step = tick_step(range);
    const int tick = std::max(2, font / 4);
    for (int k = 0; k * step <= range * 1.0001f; ++k) {
      float value = min_value + k * step;
      if (std::abs(value) < step * 1e-4f) value = 0.0f;  // not "-1e-09"
      const int x = rect.x + int(std::lround((value - min_value) / range * (rect.width - 1)));
      canvas.fill(x, rect.y + rect.height, x + 1, rect.y + rect.height + tick, glm::vec3(1.0f));
      char label[32];
      std::snprintf(label, sizeof label, "%g", value);
      canvas.line(x, rect.y + rect.height + tick, label, label_font, TextAlign::kCenter);
    }
    // The label to the right of the bar when it fits in its share, else under the tick labels.
    const int label_width = text_width(bar.label, label_font);
    if (rect.x + rect.width + gap + label_width + gap <= slot_x + slot_width)
      canvas.line(rect.x + rect.width + gap, rect.y, bar.label, label_font, TextAlign::kLeft);
    else
      canvas.line(slot_x + slot_width / 2, rect.y + rect.height + tick + line_height, bar.label,
                  label_font, TextAlign::kCenter);
  }
  if (!layout.color_bars.empty()) layout.color_bar = layout.color_bars.front();
  return layout;
}

CompareLayout compose_layout(std::span<const LayoutPanel> panels, const std::string& title,
                             const std::optional<ColorBarSpec>& bar, const Colormap& colormap) {
  return compose_layout(
      panels, title,
      bar ? std::span<const ColorBarSpec>(&*bar, 1) : std::span<const ColorBarSpec>(), colormap);
}

}  // namespace skinray
