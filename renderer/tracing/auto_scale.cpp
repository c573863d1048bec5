#include "renderer/tracing/auto_scale.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace skinray {

double round_up_125(double value) {
  if (!(value > 0.0)) return 0.0;
  const double power = std::pow(10.0, std::floor(std::log10(value)));
  // The tolerance keeps a value that already is a step (a 5 read back as 5.0000001) itself.
  for (double step : {1.0, 2.0, 5.0, 10.0})
    if (step * power * 1.000001 >= value) return step * power;
  return 10.0 * power;
}

double finite_quantile(std::span<const float> values, double q) {
  std::vector<float> finite;
  finite.reserve(values.size());
  for (float v : values)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.empty()) return 0.0;
  const std::size_t rank =
      std::clamp<std::size_t>(std::size_t(std::ceil(q * double(finite.size()))), 1, finite.size());
  std::nth_element(finite.begin(), finite.begin() + (rank - 1), finite.end());
  return finite[rank - 1];
}

double auto_error_max_deg(std::span<const float> pixel_deg) {
  return std::max(1.0, round_up_125(finite_quantile(pixel_deg, 0.99)));
}

double auto_diff_max(std::span<const float> pixel_difference) {
  std::vector<float> magnitude(pixel_difference.size());
  std::transform(pixel_difference.begin(), pixel_difference.end(), magnitude.begin(),
                 [](float d) { return std::abs(d); });
  return std::max(kMinDiffMax, round_up_125(finite_quantile(magnitude, 0.99)));
}

}  // namespace skinray
