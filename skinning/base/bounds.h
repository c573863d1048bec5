// An axis-aligned bounding box: of a posed character, of a whole animation, of what a camera
// frames. The project's one bounds type.
#pragma once

#include <limits>

#include <glm/glm.hpp>

namespace skinray {

struct Bounds {
  // Empty until a point is added (lo > hi).
  glm::vec3 lo{std::numeric_limits<float>::max()};
  glm::vec3 hi{std::numeric_limits<float>::lowest()};

  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  void extend(glm::vec3 p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
  void extend(const Bounds& other) { lo = glm::min(lo, other.lo), hi = glm::max(hi, other.hi); }
  glm::vec3 center() const { return 0.5f * (lo + hi); }
  glm::vec3 extent() const { return hi - lo; }
};

}  // namespace skinray
