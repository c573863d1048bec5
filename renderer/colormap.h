// Perceptual colour map for angle errors: viridis (matplotlib), through OpenImageIO's built-in
// table (linear RGB), sampled once into a lookup table.
#pragma once

#include <array>

#include <glm/glm.hpp>

namespace skinray {

class Colormap {
 public:
  static constexpr int kSize = 256;
  // `name`: any OpenImageIO map ("viridis", "inferno", "magma", "plasma", "turbo").
  explicit Colormap(const char* name = "viridis");
  // Linear RGB of t in [0, 1] (clamped), linearly interpolated between table entries.
  glm::vec3 operator()(float t) const;

 private:
  std::array<glm::vec3, kSize> table_{};
};

}  // namespace skinray
