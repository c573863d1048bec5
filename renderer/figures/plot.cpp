#include "renderer/figures/plot.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace skinray {

namespace {

constexpr double kMarginLeft = 66, kMarginRight = 18, kMarginTop = 34, kMarginBottom = 78;
constexpr const char* kFontFace = "DejaVu Sans";

void check_axis(const Axis& axis) {
  if (!(std::isfinite(axis.min) && std::isfinite(axis.max) && axis.min < axis.max) ||
      (axis.scale == AxisScale::kLog && !(axis.min > 0.0)))
    throw std::invalid_argument("chart axis '" + axis.label + "': bad range");
}

std::string tick_label(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", std::abs(value) < 1e-12 ? 0.0 : value);
  return text;
}

void set_font(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, kFontFace, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

// Draws `text` with its reference point placed by the fractions: (0.5, 1) centres it on (x, y)
// horizontally with its baseline there.
void show_text(cairo_t* cr, const std::string& text, double x, double y, double align_x,
               double align_y) {
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_move_to(cr, x - extents.x_bearing - align_x * extents.width,
                y - extents.y_bearing - align_y * extents.height);
  cairo_show_text(cr, text.c_str());
}

void draw_chart(cairo_t* cr, const Chart& chart, int width, int height) {
  const PlotArea area = plot_area(width, height);
  auto px = [&](double x) { return axis_to_pixel(chart.x, x, area.left, area.right); };
  auto py = [&](double y) { return axis_to_pixel(chart.y, y, area.bottom, area.top); };

  // Grid at the ticks (and the minor decades of a log axis), then the frame.
  cairo_set_line_width(cr, 1.0);
  cairo_set_source_rgb(cr, 0.90, 0.90, 0.90);
  if (chart.x.scale == AxisScale::kLog)
    for (double decade = std::pow(10.0, std::floor(std::log10(chart.x.min))); decade < chart.x.max;
         decade *= 10.0)
      for (int k = 2; k <= 9; ++k)
        if (k * decade > chart.x.min && k * decade < chart.x.max) {
          cairo_move_to(cr, std::round(px(k * decade)) + 0.5, area.top);
          cairo_line_to(cr, std::round(px(k * decade)) + 0.5, area.bottom);
        }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.78, 0.78, 0.78);
  const std::vector<double> x_ticks = axis_ticks(chart.x), y_ticks = axis_ticks(chart.y);
  for (double x : x_ticks) {
    cairo_move_to(cr, std::round(px(x)) + 0.5, area.top);
    cairo_line_to(cr, std::round(px(x)) + 0.5, area.bottom);
  }
  for (double y : y_ticks) {
    cairo_move_to(cr, area.left, std::round(py(y)) + 0.5);
    cairo_line_to(cr, area.right, std::round(py(y)) + 0.5);
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_rectangle(cr, area.left + 0.5, area.top + 0.5, area.right - area.left - 1,
                  area.bottom - area.top - 1);
  cairo_stroke(cr);

  // Ticks, their labels, the axis labels and the title.
  set_font(cr, 11);
  for (double x : x_ticks) {
    cairo_move_to(cr, std::round(px(x)) + 0.5, area.bottom);
    cairo_line_to(cr, std::round(px(x)) + 0.5, area.bottom + 5);
    cairo_stroke(cr);
    show_text(cr, tick_label(x), px(x), area.bottom + 8, 0.5, 0.0);
  }
  for (double y : y_ticks) {
    cairo_move_to(cr, area.left - 5, std::round(py(y)) + 0.5);
    cairo_line_to(cr, area.left, std::round(py(y)) + 0.5);
    cairo_stroke(cr);
    show_text(cr, tick_label(y), area.left - 8, py(y), 1.0, 0.5);
  }
  set_font(cr, 12);
  show_text(cr, chart.x.label, 0.5 * (area.left + area.right), area.bottom + 26, 0.5, 0.0);
  cairo_save(cr);
  cairo_translate(cr, 14, 0.5 * (area.top + area.bottom));
  cairo_rotate(cr, -M_PI / 2);
  show_text(cr, chart.y.label, 0, 0, 0.5, 0.5);
  cairo_restore(cr);
  // The title at 14 px, smaller when that would not fit the chart's width.
  set_font(cr, 14, true);
  cairo_text_extents_t title;
  cairo_text_extents(cr, chart.title.c_str(), &title);
  if (title.width > width - 16) set_font(cr, 14 * (width - 16) / title.width, true);
  show_text(cr, chart.title, 0.5 * width, 10, 0.5, 0.0);

  // The series, clipped to the plot area.
  cairo_save(cr);
  cairo_rectangle(cr, area.left, area.top, area.right - area.left, area.bottom - area.top);
  cairo_clip(cr);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const ChartSeries& series : chart.series) {
    cairo_set_source_rgb(cr, series.rgb[0], series.rgb[1], series.rgb[2]);
    bool drawing = false;
    for (const glm::dvec2& p : series.points) {
      const bool drawable = std::isfinite(p.x) && std::isfinite(p.y) &&
                            (chart.x.scale == AxisScale::kLinear || p.x > 0.0);
      if (!drawable) {  // a gap
        drawing = false;
        continue;
      }
      if (drawing)
        cairo_line_to(cr, px(p.x), py(p.y));
      else
        cairo_move_to(cr, px(p.x), py(p.y));
      drawing = true;
    }
    cairo_stroke(cr);
  }
  cairo_restore(cr);

  // The legend: one row under the x label.
  set_font(cr, 11);
  double x = area.left;
  const double y = area.bottom + 52;
  for (const ChartSeries& series : chart.series) {
    cairo_set_source_rgb(cr, series.rgb[0], series.rgb[1], series.rgb[2]);
    cairo_set_line_width(cr, 3.0);
    cairo_move_to(cr, x, y + 6);
    cairo_line_to(cr, x + 20, y + 6);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    show_text(cr, series.name, x + 25, y + 6, 0.0, 0.5);
    cairo_text_extents_t extents;
    cairo_text_extents(cr, series.name.c_str(), &extents);
    x += 25 + extents.x_advance + 16;
  }
}

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void check_status(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(std::string("chart: ") + what + ": " + cairo_status_to_string(status));
}

}  // namespace

PlotArea plot_area(int width, int height) {
  return {kMarginLeft, kMarginTop, width - kMarginRight, height - kMarginBottom};
}

double axis_to_pixel(const Axis& axis, double value, double pixel_at_min, double pixel_at_max) {
  const double share = axis.scale == AxisScale::kLog
                           ? std::log10(value / axis.min) / std::log10(axis.max / axis.min)
                           : (value - axis.min) / (axis.max - axis.min);
  return pixel_at_min + share * (pixel_at_max - pixel_at_min);
}

std::vector<double> axis_ticks(const Axis& axis) {
  check_axis(axis);
  std::vector<double> ticks;
  const double slack = 1e-9 * (axis.max - axis.min);
  if (axis.scale == AxisScale::kLog) {
    for (int e = static_cast<int>(std::ceil(std::log10(axis.min) - 1e-9));
         std::pow(10.0, e) <= axis.max * (1 + 1e-9); ++e)
      ticks.push_back(std::pow(10.0, e));
    if (ticks.empty()) ticks = {axis.min, axis.max};
    return ticks;
  }
  const double range = axis.max - axis.min;
  double step = std::pow(10.0, std::floor(std::log10(range / 10.0)));
  for (int k = 0; range / step > 9.0 + 1e-9; ++k) step *= k % 3 == 1 ? 2.5 : 2.0;  // 1, 2, 5
  for (double t = std::ceil((axis.min - slack) / step) * step; t <= axis.max + slack; t += step)
    ticks.push_back(t);
  return ticks;
}

std::string encode_charts(std::span<const Chart> charts, ChartFormat format, int width,
                          int height) {
  if (charts.empty()) throw std::invalid_argument("encode_charts: no chart");
  if (width < 200 || height < 150) throw std::invalid_argument("encode_charts: too small");
  for (const Chart& chart : charts) check_axis(chart.x), check_axis(chart.y);
  const int total_width = static_cast<int>(charts.size()) * width;
  std::string bytes;
  using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
  SurfacePtr surface(
      format == ChartFormat::kSvg
          ? cairo_svg_surface_create_for_stream(append_bytes, &bytes, total_width, height)
          : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, total_width, height),
      cairo_surface_destroy);
  check_status(cairo_surface_status(surface.get()), "surface");
  {
    std::unique_ptr<cairo_t, decltype(&cairo_destroy)> context(cairo_create(surface.get()),
                                                               cairo_destroy);
    cairo_t* cr = context.get();
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_paint(cr);
    for (std::size_t i = 0; i < charts.size(); ++i) {
      cairo_save(cr);
      cairo_translate(cr, static_cast<double>(i) * width, 0.0);
      draw_chart(cr, charts[i], width, height);
      cairo_restore(cr);
    }
    check_status(cairo_status(cr), "drawing");
  }
  if (format == ChartFormat::kPng)
    check_status(cairo_surface_write_to_png_stream(surface.get(), append_bytes, &bytes), "PNG");
  cairo_surface_finish(surface.get());  // an SVG surface writes its document here
  check_status(cairo_surface_status(surface.get()), "finish");
  return bytes;
}

}  // namespace skinray
