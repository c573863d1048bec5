// Line charts drawn with cairo: series of (x, y) polylines on a linear or logarithmic x axis,
// with ticks, axis labels, a legend and a title; several charts side by side in one SVG or PNG,
// encoded in memory (the caller writes the bytes, e.g. with write_file_atomically).
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace skinray {

enum class AxisScale { kLinear, kLog };

struct Axis {
  std::string label;
  double min = 0.0, max = 1.0;  // the range shown; kLog needs 0 < min < max
  AxisScale scale = AxisScale::kLinear;
};

struct ChartSeries {
  std::string name;                    // the legend entry
  std::array<double, 3> rgb{0, 0, 0};  // line colour, 0..1
  std::vector<glm::dvec2> points;      // (x, y) in data units, drawn as one polyline, clipped
};

struct Chart {
  std::string title;
  Axis x, y;  // either may be kLog; the minor grid of a log axis is drawn on x only
  std::vector<ChartSeries> series;
};

// Where a chart of `width` x `height` pixels draws its data: the plot area in pixels, inside
// margins for the title, tick labels, axis labels and the legend row below.
struct PlotArea {
  double left = 0, top = 0, right = 0, bottom = 0;
};
PlotArea plot_area(int width, int height);

// The pixel coordinate of `value` on `axis`, mapped onto [pixel_at_min, pixel_at_max] (for a y
// axis pixel_at_min is the bottom, the larger pixel value); on kLog by log10. Values outside the
// range map outside the pixel range.
double axis_to_pixel(const Axis& axis, double value, double pixel_at_min, double pixel_at_max);

// Tick positions: on kLog the powers of ten in range (and the ends when they are none); on
// kLinear multiples of a 1-2-5 step giving 4 to 10 ticks.
std::vector<double> axis_ticks(const Axis& axis);

enum class ChartFormat { kSvg, kPng };

// The charts side by side, each `width` x `height` pixels (the image is charts.size() * width
// wide), on white, as the bytes of an SVG document or a PNG file. Throws std::invalid_argument on
// an empty span, a size below 200 x 150 or a bad axis range.
std::string encode_charts(std::span<const Chart> charts, ChartFormat format, int width, int height);

}  // namespace skinray
