// Colour scales chosen from the data, so that a map shows the errors it was made for: the 99th
// percentile of the hit pixels' values, rounded up to a 1-2-5 step so that the bar reads well.
#pragma once

#include <span>

namespace skinray {

// The smallest 1, 2 or 5 times a power of ten that is >= value (value > 0; 0 for value <= 0).
// 0.3 -> 0.5, 5 -> 5, 7.3 -> 10, 12 -> 20, 51 -> 100.
double round_up_125(double value);

// The nearest-rank q-quantile (0 < q <= 1) of the finite values (NaN marks a pixel without
// hits and is skipped): the ceil(q n)-th smallest. 0 when there is none.
double finite_quantile(std::span<const float> values, double q);

// Error views: round_up_125 of the 99th percentile of the hit pixels' angles (degrees), never
// below 1 degree (so that float noise on an exact match is not magnified into colour).
double auto_error_max_deg(std::span<const float> pixel_deg);

// Signed-difference views: round_up_125 of the 99th percentile of the hit pixels' |difference|,
// never below kMinDiffMax; the map runs from -result to +result.
inline constexpr double kMinDiffMax = 0.01;
double auto_diff_max(std::span<const float> pixel_difference);

}  // namespace skinray
