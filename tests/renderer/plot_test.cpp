// Chart geometry: the axis mapping on known values, ticks, and a known distribution drawn
// through the pixels its points map to; the SVG and PNG encodings.
#include "renderer/figures/plot.h"

#include <cairo.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/figures/error_charts.h"

namespace skinray {
namespace {

TEST(Plot, LinearAxisMapsKnownValuesToKnownPixels) {
  const Axis axis{"", 0.0, 100.0, AxisScale::kLinear};
  EXPECT_DOUBLE_EQ(axis_to_pixel(axis, 0.0, 350.0, 50.0), 350.0);  // y: the minimum at the bottom
  EXPECT_DOUBLE_EQ(axis_to_pixel(axis, 25.0, 350.0, 50.0), 275.0);
  EXPECT_DOUBLE_EQ(axis_to_pixel(axis, 100.0, 350.0, 50.0), 50.0);
  EXPECT_DOUBLE_EQ(axis_to_pixel({"", -1.0, 3.0, AxisScale::kLinear}, 0.0, 10.0, 90.0), 30.0);
}

TEST(Plot, LogAxisMapsEachDecadeToTheSameWidth) {
  const Axis axis{"", 0.1, 1000.0, AxisScale::kLog};
  EXPECT_NEAR(axis_to_pixel(axis, 0.1, 0.0, 400.0), 0.0, 1e-9);
  EXPECT_NEAR(axis_to_pixel(axis, 1.0, 0.0, 400.0), 100.0, 1e-9);
  EXPECT_NEAR(axis_to_pixel(axis, 10.0, 0.0, 400.0), 200.0, 1e-9);
  EXPECT_NEAR(axis_to_pixel(axis, 1000.0, 0.0, 400.0), 400.0, 1e-9);
  EXPECT_NEAR(axis_to_pixel(axis, std::sqrt(10.0), 0.0, 400.0), 150.0, 1e-9);
}

TEST(Plot, TicksAreDecadesOrOneTwoFiveSteps) {
  EXPECT_EQ(axis_ticks({"", 0.1, 180.0, AxisScale::kLog}),
            (std::vector<double>{0.1, 1.0, 10.0, 100.0}));
  const std::vector<double> percent = axis_ticks({"", 0.0, 100.0, AxisScale::kLinear});
  ASSERT_EQ(percent.size(), 6u);
  for (std::size_t i = 0; i < percent.size(); ++i) EXPECT_NEAR(percent[i], 20.0 * i, 1e-9);
  const std::vector<double> time = axis_ticks({"", 0.0, 2.0, AxisScale::kLinear});
  ASSERT_EQ(time.size(), 5u);  // 0, 0.5, ..., 2
  EXPECT_NEAR(time[1], 0.5, 1e-12);
  EXPECT_NEAR(time.back(), 2.0, 1e-12);
  const std::vector<double> degrees = axis_ticks({"", 0.0, 13.0, AxisScale::kLinear});
  EXPECT_EQ(degrees.size(), 7u);  // 0, 2, ..., 12
}

TEST(Plot, CdfOfKnownAnglesIsTheShareAtOrUnderEachX) {
  const std::vector<double> angles = {10.0, 0.5, 2.0, 1.0};
  const std::vector<glm::dvec2> points = angle_cdf_points(angles, 200);
  ASSERT_EQ(points.size(), 200u);
  EXPECT_DOUBLE_EQ(points.front().x, kCdfMinDeg);
  EXPECT_DOUBLE_EQ(points.back().x, kCdfMaxDeg);
  for (const glm::dvec2& p : points) {
    const double expected = 25.0 * ((p.x >= 0.5) + (p.x >= 1.0) + (p.x >= 2.0) + (p.x >= 10.0));
    EXPECT_DOUBLE_EQ(p.y, expected) << "at " << p.x;
  }
  EXPECT_TRUE(angle_cdf_points({}).empty());
}

// The decoded PNG as ARGB32 pixels.
struct Raster {
  int width = 0, height = 0;
  std::vector<uint32_t> pixels;
  uint32_t at(double x, double y) const {
    return pixels[static_cast<std::size_t>(std::floor(y)) * width +
                  static_cast<std::size_t>(std::floor(x))];
  }
};

Raster decode_png(const std::string& png) {
  struct Reader {
    const std::string* bytes;
    std::size_t offset = 0;
  } reader{&png};
  auto read = [](void* closure, unsigned char* data, unsigned int length) {
    Reader& r = *static_cast<Reader*>(closure);
    if (r.offset + length > r.bytes->size()) return CAIRO_STATUS_READ_ERROR;
    std::memcpy(data, r.bytes->data() + r.offset, length);
    r.offset += length;
    return CAIRO_STATUS_SUCCESS;
  };
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create_from_png_stream(read, &reader), cairo_surface_destroy);
  Raster raster;
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) return raster;
  cairo_surface_t* image = surface.get();
  cairo_surface_flush(image);
  raster.width = cairo_image_surface_get_width(image);
  raster.height = cairo_image_surface_get_height(image);
  const int stride = cairo_image_surface_get_stride(image);
  const unsigned char* data = cairo_image_surface_get_data(image);
  for (int y = 0; y < raster.height; ++y)
    for (int x = 0; x < raster.width; ++x) {
      uint32_t pixel;
      std::memcpy(&pixel, data + y * stride + 4 * x, 4);
      raster.pixels.push_back(pixel);
    }
  return raster;
}

// Within 40 of pure red, 0xAARRGGBB.
bool is_red(uint32_t pixel) {
  const int r = pixel >> 16 & 255, g = pixel >> 8 & 255, b = pixel & 255;
  return r > 215 && g < 40 && b < 40;
}

TEST(Plot, AKnownCdfIsDrawnThroughItsMappedPoints) {
  Chart chart;
  chart.title = "test";
  chart.x = {"angle", kCdfMinDeg, kCdfMaxDeg, AxisScale::kLog};
  chart.y = {"share", 0.0, 100.0, AxisScale::kLinear};
  chart.series.push_back({"red", {1.0, 0.0, 0.0}, angle_cdf_points({{0.5, 1.0, 2.0, 10.0}})});
  constexpr int kWidth = 600, kHeight = 420;
  const std::vector<Chart> charts = {chart, chart};  // the second one to the right
  const Raster raster = decode_png(encode_charts(charts, ChartFormat::kPng, kWidth, kHeight));
  ASSERT_EQ(raster.width, 2 * kWidth);
  ASSERT_EQ(raster.height, kHeight);
  const PlotArea area = plot_area(kWidth, kHeight);
  auto px = [&](double x) { return axis_to_pixel(chart.x, x, area.left, area.right); };
  auto py = [&](double y) { return axis_to_pixel(chart.y, y, area.bottom, area.top); };
  for (double offset : {0.0, double{kWidth}}) {
    // On the steps: 25% between 0.5 and 1 degree, 50% to 2, 75% to 10; and the risers.
    EXPECT_TRUE(is_red(raster.at(offset + px(0.7), py(25.0))));
    EXPECT_TRUE(is_red(raster.at(offset + px(1.4), py(50.0))));
    EXPECT_TRUE(is_red(raster.at(offset + px(4.0), py(75.0))));
    EXPECT_TRUE(is_red(raster.at(offset + px(10.0), py(87.5))));
    // Off the curve: above and below the steps.
    EXPECT_FALSE(is_red(raster.at(offset + px(0.7), py(60.0))));
    EXPECT_FALSE(is_red(raster.at(offset + px(4.0), py(40.0))));
    EXPECT_FALSE(is_red(raster.at(offset + px(0.2), py(50.0))));
    EXPECT_EQ(raster.at(offset + px(4.0), py(40.0)) & 0xffffff, 0xffffffu);  // white background
  }
}

TEST(Plot, SvgIsAnSvgDocument) {
  Chart chart;
  chart.title = "svg";
  chart.x = {"x", 0.0, 1.0, AxisScale::kLinear};
  chart.y = {"y", 0.0, 1.0, AxisScale::kLinear};
  chart.series.push_back({"line", {0.0, 0.0, 1.0}, {{0.0, 0.0}, {1.0, 1.0}}});
  const std::string svg = encode_charts(std::span(&chart, 1), ChartFormat::kSvg, 400, 300);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"400"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_THROW(encode_charts({}, ChartFormat::kSvg, 400, 300), std::invalid_argument);
  chart.x = {"x", 0.0, 1.0, AxisScale::kLog};  // log from 0
  EXPECT_THROW(encode_charts(std::span(&chart, 1), ChartFormat::kSvg, 400, 300),
               std::invalid_argument);
}

TEST(ErrorCharts, P95OverTimeHasOneCurvePerApproximation) {
  std::vector<TimeErrorStats> over_time(3);
  for (int i = 0; i < 3; ++i) {
    over_time[i].time = 0.5 * i;
    over_time[i].vs_exact[method_index(NormalMethod::kEq2)].p95_deg = 4.0 * i;
  }
  const std::vector<NormalMethod> methods = {NormalMethod::kExact, NormalMethod::kEq2};
  const Chart chart = p95_over_time_chart(over_time, methods);
  ASSERT_EQ(chart.series.size(), 1u);  // exact against itself is left out
  EXPECT_EQ(chart.series[0].name, "eq2");
  EXPECT_EQ(chart.series[0].points, (std::vector<glm::dvec2>{{0.0, 0.0}, {0.5, 4.0}, {1.0, 8.0}}));
  EXPECT_DOUBLE_EQ(chart.x.min, 0.0);
  EXPECT_DOUBLE_EQ(chart.x.max, 1.0);
  EXPECT_GE(chart.y.max, 8.0);
}

TEST(ErrorCharts, OverTimeFollowsTheStatisticAskedFor) {
  std::vector<TimeErrorStats> over_time(2);
  for (int i = 0; i < 2; ++i) {
    AngleErrorStats& e = over_time[i].vs_exact[method_index(NormalMethod::kEq2)];
    over_time[i].time = i;
    e.p95_deg = 1.0 + i, e.p99_deg = 3.0 + i, e.max_deg = 10.0 + i, e.over15 = 0.25 * i;
    over_time[i].vs_exact[method_index(NormalMethod::kEq3)] = e;  // one curve with eq2
  }
  const std::vector<NormalMethod> methods = {NormalMethod::kEq2, NormalMethod::kEq3};
  const auto points = [&](OverTimeMeasure measure) {
    const Chart chart = over_time_chart(over_time, methods, measure);
    EXPECT_EQ(chart.series.size(), 1u);
    EXPECT_EQ(chart.series[0].name, "eq2 = eq3");
    return chart.series[0].points;
  };
  EXPECT_EQ(points(OverTimeMeasure::kP99), (std::vector<glm::dvec2>{{0, 3}, {1, 4}}));
  EXPECT_EQ(points(OverTimeMeasure::kMax), (std::vector<glm::dvec2>{{0, 10}, {1, 11}}));
  EXPECT_EQ(points(OverTimeMeasure::kOver15), (std::vector<glm::dvec2>{{0, 0}, {1, 25}}));
  EXPECT_EQ(over_time_chart(over_time, methods, OverTimeMeasure::kOver15).y.label,
            "vertices over 15 degrees (%)");
}

}  // namespace
}  // namespace skinray
