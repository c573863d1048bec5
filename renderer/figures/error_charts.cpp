#include "renderer/figures/error_charts.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "skinning/angle_error.h"
#include "skinning/method_agreement.h"

namespace skinray {

std::array<double, 3> method_colour(NormalMethod method) {
  return method_facts(method).chart_colour;
}

std::vector<glm::dvec2> angle_cdf_points(std::span<const double> angles_deg, int samples) {
  std::vector<glm::dvec2> points;
  if (angles_deg.empty() || samples < 2) return points;
  std::vector<double> sorted(angles_deg.begin(), angles_deg.end());
  std::sort(sorted.begin(), sorted.end());
  const double decades = std::log10(kCdfMaxDeg / kCdfMinDeg);
  for (int i = 0; i < samples; ++i) {
    const double x =
        i + 1 == samples ? kCdfMaxDeg : kCdfMinDeg * std::pow(10.0, decades * i / (samples - 1));
    const auto at_or_under = std::upper_bound(sorted.begin(), sorted.end(), x) - sorted.begin();
    points.emplace_back(x, 100.0 * static_cast<double>(at_or_under) / sorted.size());
  }
  return points;
}

Chart angle_cdf_chart(const PreparedCharacter& prepared, const PosedCharacter& posed,
                      std::span<const NormalMethod> methods, NormalMethod reference,
                      const std::vector<std::vector<NormalMethod>>& agreeing) {
  const std::string against(method_name(reference));
  Chart chart;
  chart.title = "Vertices within each angle of " + against;
  chart.x = {"angle to " + against + " (degrees, log scale)", kCdfMinDeg, kCdfMaxDeg,
             AxisScale::kLog};
  chart.y = {"vertices at or under (%)", 0.0, 100.0, AxisScale::kLinear};
  const VertexGroups everything = one_group(prepared);
  for (const auto& [m, label] : one_per_group(methods, agreeing)) {
    if (m == reference) continue;
    chart.series.push_back(
        {label, method_colour(m),
         angle_cdf_points(grouped_angles(prepared, posed, m, reference, everything)[0])});
  }
  return chart;
}

namespace {

// The measure's value of one method at one time, its axis label and the chart's title.
double measured(const AngleErrorStats& e, OverTimeMeasure measure) {
  switch (measure) {
    case OverTimeMeasure::kP95:
      return e.p95_deg;
    case OverTimeMeasure::kP99:
      return e.p99_deg;
    case OverTimeMeasure::kMax:
      return e.max_deg;
    case OverTimeMeasure::kOver15:
      return 100.0 * e.over15;
  }
  return 0.0;
}

struct MeasureText {
  const char* title;
  const char* axis;
};

MeasureText measure_text(OverTimeMeasure measure) {
  switch (measure) {
    case OverTimeMeasure::kP95:
      return {"95th percentile of the angle to exact over time", "p95 angle to exact (degrees)"};
    case OverTimeMeasure::kP99:
      return {"99th percentile of the angle to exact over time", "p99 angle to exact (degrees)"};
    case OverTimeMeasure::kMax:
      return {"largest angle to exact over time", "max angle to exact (degrees)"};
    case OverTimeMeasure::kOver15:
      return {"share of vertices more than 15 degrees from exact over time",
              "vertices over 15 degrees (%)"};
  }
  return {"", ""};
}

}  // namespace

Chart over_time_chart(std::span<const TimeErrorStats> over_time,
                      std::span<const NormalMethod> methods, OverTimeMeasure measure) {
  Chart chart;
  const MeasureText text = measure_text(measure);
  chart.title = text.title;
  const double tolerance = measure == OverTimeMeasure::kOver15 ? 1e-7 : kAgreementDeg;
  const auto value = [measure](const TimeErrorStats& at, NormalMethod m) {
    return measured(at.vs_exact[method_index(m)], measure);
  };
  // Methods whose curves coincide at every time, grouped as agreeing_methods groups normals.
  std::vector<std::vector<NormalMethod>> coinciding;
  for (NormalMethod m : methods) {
    const auto same = std::find_if(coinciding.begin(), coinciding.end(), [&](const auto& group) {
      return std::all_of(over_time.begin(), over_time.end(), [&](const TimeErrorStats& at) {
        return std::abs(value(at, m) - value(at, group.front())) <= tolerance;
      });
    });
    if (same != coinciding.end() && m != NormalMethod::kExact &&
        same->front() != NormalMethod::kExact)
      same->push_back(m);
    else
      coinciding.push_back({m});
  }
  double highest = 0.0;
  for (const auto& [m, label] : one_per_group(methods, coinciding)) {
    if (m == NormalMethod::kExact) continue;
    ChartSeries& series = chart.series.emplace_back();
    series.name = label;
    series.rgb = method_colour(m);
    for (const TimeErrorStats& at : over_time) {
      series.points.emplace_back(at.time, value(at, m));
      highest = std::max(highest, value(at, m));
    }
  }
  const double start = over_time.empty() ? 0.0 : over_time.front().time;
  const double end = over_time.empty() ? 1.0 : over_time.back().time;
  chart.x = {"time (s)", start, end > start ? end : start + 1.0, AxisScale::kLinear};
  // Headroom above the worst sample, at least 1 (degree or percent); the ticks give round
  // numbers.
  chart.y = {text.axis, 0.0, std::max(1.0, 1.08 * highest), AxisScale::kLinear};
  return chart;
}

Chart p95_over_time_chart(std::span<const TimeErrorStats> over_time,
                          std::span<const NormalMethod> methods) {
  return over_time_chart(over_time, methods, OverTimeMeasure::kP95);
}

}  // namespace skinray
