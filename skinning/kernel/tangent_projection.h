// The one place where a posed tangent is made a unit vector in the tangent plane of its normal.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "skinning/degenerate_normal.h"
#include "skinning/rest_preparation.h"

namespace skinray {

// t with its part along the unit normal n removed, normalized (Gram-Schmidt). Where nothing is
// left off n (t zero, or along n, by the normal fallback test of skinning_job.h), or t is not
// finite: tangent_frame(n)'s t1, a valid if arbitrary tangent, and false.
inline bool project_tangent(glm::vec3 t, glm::vec3 n, glm::vec3* out) {
  const float scale2 = glm::dot(t, t);
  t -= glm::dot(t, n) * n;
  const float len2 = glm::dot(t, t);
  if (len2 > kZeroNormalLength2 && len2 > kDegenerateSine2 * scale2 && std::isfinite(len2)) {
    *out = t / std::sqrt(len2);
    return true;
  }
  *out = tangent_frame(n).t1;
  return false;
}

}  // namespace skinray
