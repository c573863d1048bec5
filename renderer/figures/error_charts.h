// The charts of `stats --plot` and of the report: how the per-vertex angle errors of each
// method are distributed (cumulative share under each error), and their p95 over time.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/figures/plot.h"
#include "skinning/error_over_time.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// The angle range of the distribution charts, degrees (log x axis).
inline constexpr double kCdfMinDeg = 0.1, kCdfMaxDeg = 180.0;

// One colour per method, the same in every chart.
std::array<double, 3> method_colour(NormalMethod method);

// The share (percent) of `angles_deg` at or under x, at `samples` log-spaced x from kCdfMinDeg to
// kCdfMaxDeg (both included): (x, share) points of the empirical distribution function.
std::vector<glm::dvec2> angle_cdf_points(std::span<const double> angles_deg, int samples = 1000);

// One curve per method of `methods` other than `reference` itself (identically 0 there), of its
// per-vertex angles to `reference` (grouped_angles() rules); methods that give the same normals
// (`agreeing`, agreeing_methods of this pose) share one curve named by all of them ("eq3 =
// blended"). `posed` must hold them all.
Chart angle_cdf_chart(const PreparedCharacter& prepared, const PosedCharacter& posed,
                      std::span<const NormalMethod> methods, NormalMethod reference,
                      const std::vector<std::vector<NormalMethod>>& agreeing = {});

// Which statistic of the angle to exact a chart over time follows.
enum class OverTimeMeasure { kP95, kP99, kMax, kOver15 };

// One statistic against exact over time (kOver15 in percent of the vertices), one curve per
// method of `methods` other than exact; methods whose values agree within kAgreementDeg (kOver15:
// within 1e-7 of a share) at every time share one curve named by all of them.
Chart over_time_chart(std::span<const TimeErrorStats> over_time,
                      std::span<const NormalMethod> methods, OverTimeMeasure measure);

// over_time_chart of the p95.
Chart p95_over_time_chart(std::span<const TimeErrorStats> over_time,
                          std::span<const NormalMethod> methods);

}  // namespace skinray
