#include "renderer/images/palette_dither.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace skinray {

namespace {

int squared_distance(const Rgb8& entry, const Rgb8& colour) {
  int sum = 0;
  for (int k = 0; k < 3; ++k) sum += (int(entry[k]) - colour[k]) * (int(entry[k]) - colour[k]);
  return sum;
}

}  // namespace

NearestPaletteIndex::NearestPaletteIndex(std::span<const Rgb8> palette)
    : palette_(palette), cells_(kCellsPerSide * kCellsPerSide * kCellsPerSide) {
  if (palette.empty() || palette.size() > 256)
    throw std::invalid_argument("NearestPaletteIndex: a palette has 1 to 256 entries");
}

const NearestPaletteIndex::Cell& NearestPaletteIndex::fill(int cell) {
  constexpr int kWidth = 256 / kCellsPerSide;
  const int lo[3] = {(cell >> (2 * kCellBits)) * kWidth,
                     ((cell >> kCellBits) & (kCellsPerSide - 1)) * kWidth,
                     (cell & (kCellsPerSide - 1)) * kWidth};
  // Per entry, the squared distance to the cell (0 inside) and to its farthest corner.
  std::array<int, 256> near{}, far{};
  int best_far = std::numeric_limits<int>::max();
  for (std::size_t i = 0; i < palette_.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int c = palette_[i][k], a = lo[k], b = lo[k] + kWidth - 1;
      const int outside = c < a ? a - c : c > b ? c - b : 0;
      const int farthest = std::max(c - a, b - c);
      near[i] += outside * outside;
      far[i] += farthest * farthest;
    }
    best_far = std::min(best_far, far[i]);
  }
  Cell& filled = cells_[cell];
  filled.first = static_cast<uint32_t>(candidates_.size());
  // At most, not below: an entry exactly that far may tie, and a tie goes to the lower index.
  for (std::size_t i = 0; i < palette_.size(); ++i)
    if (near[i] <= best_far) candidates_.push_back(static_cast<uint8_t>(i));
  filled.count = static_cast<uint32_t>(candidates_.size()) - filled.first;
  return filled;
}

uint8_t NearestPaletteIndex::operator()(Rgb8 colour) {
  constexpr int kShift = 8 - kCellBits;  // a code's cell along its axis
  const int cell = (colour[0] >> kShift) << (2 * kCellBits) | (colour[1] >> kShift) << kCellBits |
                   (colour[2] >> kShift);
  const Cell& c = cells_[cell].count ? cells_[cell] : fill(cell);
  uint8_t best = candidates_[c.first];
  int best_distance = squared_distance(palette_[best], colour);
  for (uint32_t j = c.first + 1; j < c.first + c.count; ++j) {
    const int d = squared_distance(palette_[candidates_[j]], colour);
    if (d < best_distance) best = candidates_[j], best_distance = d;  // in index order
  }
  return best;
}

std::vector<Rgb8> pixel_means(std::span<const uint8_t> r, std::span<const uint8_t> g,
                              std::span<const uint8_t> b, std::span<const uint8_t> indices,
                              std::span<const Rgb8> palette) {
  std::vector<std::array<uint64_t, 4>> sums(palette.size(), {0, 0, 0, 0});  // r, g, b, count
  for (std::size_t i = 0; i < indices.size(); ++i) {
    std::array<uint64_t, 4>& sum = sums.at(indices[i]);
    sum[0] += r[i], sum[1] += g[i], sum[2] += b[i], sum[3] += 1;
  }
  std::vector<Rgb8> means(palette.begin(), palette.end());
  for (std::size_t e = 0; e < palette.size(); ++e)
    if (const uint64_t n = sums[e][3])
      for (int k = 0; k < 3; ++k)
        means[e][k] = static_cast<uint8_t>((2 * sums[e][k] + n) / (2 * n));
  return means;
}

std::vector<uint8_t> dither_to_palette(std::span<const uint8_t> r, std::span<const uint8_t> g,
                                       std::span<const uint8_t> b, int width, int height,
                                       std::span<const Rgb8> palette) {
  const std::size_t count = static_cast<std::size_t>(width) * height;
  if (r.size() != count || g.size() != count || b.size() != count)
    throw std::invalid_argument("dither_to_palette: planes of the wrong size");
  NearestPaletteIndex nearest(palette);
  std::vector<uint8_t> indices(count);
  const std::span<const uint8_t> planes[3] = {r, g, b};
  // The error carried to this row and to the next, per channel, one pixel of padding each side.
  const std::size_t padded = static_cast<std::size_t>(width) + 2;
  std::vector<float> here(3 * padded, 0.0f), below(3 * padded, 0.0f);
  Rgb8 last_colour = {0, 0, 0};
  uint8_t last_index = nearest(last_colour);
  for (int y = 0; y < height; ++y) {
    const bool rightwards = y % 2 == 0;
    const int step = rightwards ? 1 : -1;
    for (int i = 0; i < width; ++i) {
      const int x = rightwards ? i : width - 1 - i;
      const std::size_t pixel = static_cast<std::size_t>(y) * width + x;
      const std::size_t at = static_cast<std::size_t>(x) + 1;  // padded column
      float wanted[3];
      Rgb8 rounded;
      for (int k = 0; k < 3; ++k) {
        // Clamped to the cube, so that error beyond the palette's reach does not pile up.
        wanted[k] = std::clamp(planes[k][pixel] + here[k * padded + at], 0.0f, 255.0f);
        rounded[k] = static_cast<uint8_t>(wanted[k] + 0.5f);  // >= 0: rounds to nearest
      }
      // Most pixels of a frame are its flat background: the same colour as the one before.
      if (rounded != last_colour) last_colour = rounded, last_index = nearest(rounded);
      const uint8_t index = last_index;
      indices[pixel] = index;
      for (int k = 0; k < 3; ++k) {
        const float error = wanted[k] - palette[index][k];
        float* row = &here[k * padded];
        float* next = &below[k * padded];
        row[at + step] += error * (7.0f / 16.0f);
        next[at - step] += error * (3.0f / 16.0f);
        next[at] += error * (5.0f / 16.0f);
        next[at + step] += error * (1.0f / 16.0f);
      }
    }
    std::swap(here, below);
    std::fill(below.begin(), below.end(), 0.0f);
  }
  return indices;
}

}  // namespace skinray
