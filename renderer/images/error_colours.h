// Angle errors coloured as the stills' error views colour them, for files other tools show
// (`pose --error-colors`: PLY vertex colours that Blender and MeshLab display).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace skinray {

// Per angle (degrees), the colour map (viridis, Colormap) at angle / error_max_deg, clamped to
// its ends, as 8-bit sRGB encoded by encode_srgb8: the bytes a still's error-view pixel of that
// angle has (panel_pixels.h computes the map's value the same way, in float). Flipped normals
// are not hatched here: over the top they take the top colour.
std::vector<std::array<uint8_t, 3>> error_colours_srgb8(std::span<const float> angles_deg,
                                                        float error_max_deg);

}  // namespace skinray
