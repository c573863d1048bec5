#include "renderer/images/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "renderer/images/image_output.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"

namespace skinray {

namespace fs = std::filesystem;

namespace {

// `width` x `height` RGB codes as an 8-bit PNG, written whole or not at all.
void write_codes(const std::vector<uint8_t>& codes, int width, int height, const fs::path& path) {
  write_file_atomically(
      path, image_library().encode(path.string(), width, height, codes.data(), nullptr));
}

// |render - expected| x `scale` of RGB, as codes; `row_width` and `x0` place it in a wider row.
void put_amplified_difference(const StoredImage& render, const StoredImage& expected, float scale,
                              std::vector<uint8_t>& codes, int row_width, int x0) {
  for (int y = 0; y < render.height; ++y)
    for (int x = 0; x < render.width; ++x) {
      const std::size_t p = std::size_t(y) * render.width + x;
      for (int c = 0; c < 3; ++c) {
        const float d = std::abs(render.values[p * render.channels + c] -
                                 expected.values[p * expected.channels + c]);
        codes[(std::size_t(y) * row_width + x0 + x) * 3 + c] = stored_to_code(d * scale);
      }
    }
}

// The difference images need what compare_images checks: the same size, RGB at least.
void require_comparable(const StoredImage& render, const StoredImage& expected) {
  if (render.width != expected.width || render.height != expected.height || render.channels < 3 ||
      expected.channels < 3)
    throw std::invalid_argument("difference image: the images differ in size or are not RGB");
}

void put_values(const StoredImage& image, std::vector<uint8_t>& codes, int row_width, int x0) {
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c)
        codes[(std::size_t(y) * row_width + x0 + x) * 3 + c] =
            stored_to_code(image.values[(std::size_t(y) * image.width + x) * image.channels + c]);
}

}  // namespace

std::string ImageComparison::summary(const CompareThresholds& t) const {
  if (!problem.empty()) return problem;
  char text[320];
  std::snprintf(text, sizeof text,
                "%ld of %ld pixels (%.3f%%) above fail %.4g (%.1f/255; allowed %.3g%%); max error "
                "%.4g (%.1f/255), mean %.4g (%.3f/255), PSNR %.1f dB",
                failing_pixels, pixels, failing_percent(), t.fail, t.fail * 255.0, t.failpercent,
                max_error, max_error * 255.0, mean_error, mean_error * 255.0, psnr);
  return text;
}

StoredImage srgb8_values(const Image& image) {
  const Srgb8Pixels codes = encode_srgb8(image);
  StoredImage values{image.width, image.height, 3, false, std::vector<float>(codes.size())};
  // Times the reciprocal, as OpenImageIO converts 8-bit codes read from a file: the same bits.
  for (std::size_t i = 0; i < codes.size(); ++i) values.values[i] = codes[i] * (1.0f / 255.0f);
  return values;
}

StoredImage read_image_values(const fs::path& path, std::size_t max_bytes) {
  return image_library().read(path.string(), max_bytes);
}

StoredImage read_expected_image(const fs::path& path, const StoredImage& render,
                                std::size_t max_bytes) {
  StoredImage header = image_library().read_header(path.string());
  if (header.width != render.width || header.height != render.height) return header;
  return read_image_values(path, max_bytes);
}

ImageComparison compare_images(const StoredImage& render, const StoredImage& expected,
                               const CompareThresholds& thresholds) {
  ImageComparison result;
  if (render.width != expected.width || render.height != expected.height || render.channels < 3 ||
      expected.channels < 3) {
    result.problem = "the render is " + std::to_string(render.width) + "x" +
                     std::to_string(render.height) + "x" + std::to_string(render.channels) +
                     ", the expected image " + std::to_string(expected.width) + "x" +
                     std::to_string(expected.height) + "x" + std::to_string(expected.channels);
    return result;
  }
  const ImageDifference compared =
      image_library().compare(render, expected, float(thresholds.fail));
  result.pixels = long(render.width) * render.height;
  result.failing_pixels = compared.failing_pixels;
  result.max_error = compared.max_error;
  result.mean_error = compared.mean_error;
  result.psnr = compared.psnr;
  result.passed = result.failing_percent() <= thresholds.failpercent &&
                  result.max_error <= thresholds.hardfail &&
                  result.mean_error <= thresholds.meanfail;
  return result;
}

void write_amplified_difference(const StoredImage& render, const StoredImage& expected, float scale,
                                const fs::path& path) {
  require_comparable(render, expected);
  std::vector<uint8_t> codes(std::size_t(render.width) * render.height * 3);
  put_amplified_difference(render, expected, scale, codes, render.width, 0);
  write_codes(codes, render.width, render.height, path);
}

void write_side_by_side(const StoredImage& render, const StoredImage& expected, float scale,
                        const fs::path& path) {
  require_comparable(render, expected);
  const int w = render.width, h = render.height;
  std::vector<uint8_t> codes(std::size_t(3 * w) * h * 3);
  put_values(expected, codes, 3 * w, 0);
  put_values(render, codes, 3 * w, w);
  put_amplified_difference(render, expected, scale, codes, 3 * w, 2 * w);
  write_codes(codes, 3 * w, h, path);
}

}  // namespace skinray
