// Comparing a render with an expected image as OpenImageIO's idiff does (ImageBufAlgo::compare
// on the 8-bit sRGB values, RGB channels), with idiff's thresholds; and the images that show a
// failed comparison (amplified difference, side by side). `skinray check` and the golden tests
// both compare through this.
#pragma once

#include <filesystem>
#include <limits>
#include <string>

#include "renderer/images/image.h"
#include "renderer/images/image_library.h"

namespace skinray {

// idiff's names and meanings, values in 0..1 (one 8-bit code is 1/255): a pixel fails when any
// channel differs by more than `fail`; the comparison fails when more than `failpercent` percent
// of the pixels fail, or any channel of any pixel differs by more than `hardfail`. `meanfail`
// (not an idiff option) fails it when the mean difference over all channels exceeds it: a faint
// change everywhere, below `fail`. The defaults are the project's golden tolerance: a pixel
// fails from 4 codes, 0.1% may (Embree's SSE and AVX kernels flip a few silhouette samples),
// and a mean of 1.5 codes fails.
struct CompareThresholds {
  double fail = 3.5 / 255.0;
  double failpercent = 0.1;
  double hardfail = std::numeric_limits<double>::infinity();
  double meanfail = 1.5 / 255.0;
};

struct ImageComparison {
  bool passed = false;
  std::string problem;  // set when the images could not be compared (size, channels)
  long pixels = 0, failing_pixels = 0;
  double max_error = 0.0, mean_error = 0.0;  // 0..1, over the RGB channels
  double psnr = 0.0;                         // dB; infinite for identical images
  double failing_percent() const { return pixels ? 100.0 * failing_pixels / pixels : 0.0; }
  // "12 of 19200 pixels (0.063%) above 0.0137 (allowed 0.1%); max 0.0510, mean 0.00021,
  // PSNR 61.2 dB" or the problem.
  std::string summary(const CompareThresholds& thresholds) const;
};

// The image as the 8-bit sRGB PNG it would be written as (its codes, as stored values).
StoredImage srgb8_values(const Image& image);

// An image file's values as stored (8-bit: code/255). Throws InputError naming the file, and
// before decoding when they would need more than `max_bytes` (0: no limit).
StoredImage read_image_values(const std::filesystem::path& path, std::size_t max_bytes = 0);

// The expected image of a comparison with `render`: only its header when its size differs (the
// comparison then says so without decoding a file of any size), else its values within
// `max_bytes` (read_image_values).
StoredImage read_expected_image(const std::filesystem::path& path, const StoredImage& render,
                                std::size_t max_bytes);

ImageComparison compare_images(const StoredImage& render, const StoredImage& expected,
                               const CompareThresholds& thresholds);

// |render - expected| x `scale` (RGB), and [expected | render | that difference] side by side,
// each written as an 8-bit image whole or not at all. The images must be comparable (same
// size, RGB: compare_images gave no problem), else std::invalid_argument. Throws InputError on
// a failed write.
void write_amplified_difference(const StoredImage& render, const StoredImage& expected, float scale,
                                const std::filesystem::path& path);
void write_side_by_side(const StoredImage& render, const StoredImage& expected, float scale,
                        const std::filesystem::path& path);

}  // namespace skinray
