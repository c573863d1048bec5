// 8-bit RGB onto a palette of at most 256 colours with error diffusion (what the GIF writer
// does with each frame's median-cut palette), and the exact nearest-entry search it needs.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace skinray {

using Rgb8 = std::array<uint8_t, 3>;

// The index of the palette entry nearest to a colour (squared RGB distance; on a tie the lowest
// index, as a search of every entry in order gives), without comparing against every entry: the
// colour cube is cut into 16^3 cells, and a cell, the first time a colour falls in it, gets its
// candidates: the entries whose distance to the cell is at most the smallest distance any entry
// has to the cell's farthest corner. No other entry can be nearest to a colour in the cell, so
// the search over the candidates (a few, against 256) is exact.
class NearestPaletteIndex {
 public:
  // `palette`: 1 to 256 entries, kept by reference (it must outlive this).
  explicit NearestPaletteIndex(std::span<const Rgb8> palette);
  uint8_t operator()(Rgb8 colour);

 private:
  static constexpr int kCellBits = 4;  // 16 cells a side, each 16 codes wide
  static constexpr int kCellsPerSide = 1 << kCellBits;
  struct Cell {
    uint32_t first = 0, count = 0;  // in candidates_; count 0: not filled yet
  };
  const Cell& fill(int cell);

  std::span<const Rgb8> palette_;
  std::vector<Cell> cells_;
  std::vector<uint8_t> candidates_;
};

// `palette` with each entry moved to the mean colour (rounded) of the pixels whose index in
// `indices` is that entry's; entries no pixel uses stay. giflib's median cut gives each box the
// unweighted mean of its 5-bit cells times 8, up to 7 codes off its pixels (a flat background
// too, which dithering would then speckle, and 255 out of reach).
std::vector<Rgb8> pixel_means(std::span<const uint8_t> r, std::span<const uint8_t> g,
                              std::span<const uint8_t> b, std::span<const uint8_t> indices,
                              std::span<const Rgb8> palette);

// The palette index of every pixel of the planes `r`, `g`, `b` (width x height, row by row) by
// Floyd-Steinberg error diffusion in 8-bit code space, rows alternating direction (serpentine,
// so that the error does not drift one way). Local means follow the input within the palette's
// hull; smooth shading does not band.
std::vector<uint8_t> dither_to_palette(std::span<const uint8_t> r, std::span<const uint8_t> g,
                                       std::span<const uint8_t> b, int width, int height,
                                       std::span<const Rgb8> palette);

}  // namespace skinray
