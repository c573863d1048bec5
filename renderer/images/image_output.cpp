#include "renderer/images/image_output.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "renderer/images/image_library.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"

namespace skinray {

namespace fs = std::filesystem;

namespace {

// Linear to 8-bit sRGB, rounded to nearest as OpenImageIO converts float to 8 bits, without a
// pow per channel: thresholds[v] is the smallest linear value that encodes to code v + 1, and
// a table over 4096 bins gives the code at each bin's lower edge; a bin spans at most two codes.
class SrgbEncoder {
 public:
  SrgbEncoder() {
    for (int v = 0; v < 255; ++v) {
      // Bisect linear_to_srgb(c) * 255 >= v + 0.5 on [0, 1]: it is increasing.
      float lo = 0.0f, hi = 1.0f;
      for (int i = 0; i < 40; ++i) {
        const float mid = 0.5f * (lo + hi);
        (linear_to_srgb(mid) * 255.0f >= v + 0.5f ? hi : lo) = mid;
      }
      thresholds_[v] = hi;
    }
    for (int b = 0; b < kBins; ++b)
      bin_code_[b] = static_cast<uint8_t>(
          std::upper_bound(thresholds_.begin(), thresholds_.end(), float(b) / kBins) -
          thresholds_.begin());
  }
  uint8_t operator()(float c) const {
    if (!(c > 0.0f)) return 0;  // also NaN
    if (c >= 1.0f) return 255;
    int code = bin_code_[static_cast<int>(c * kBins)];
    while (code < 255 && c >= thresholds_[code]) ++code;
    return static_cast<uint8_t>(code);
  }

 private:
  static constexpr int kBins = 4096;
  std::array<float, 255> thresholds_{};
  std::array<uint8_t, kBins> bin_code_{};
};

}  // namespace

void check_image_path(const fs::path& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".png" && ext != ".tif" && ext != ".tiff" && ext != ".jpg" &&
      ext != ".jpeg")
    throw InputError(path.string() +
                     ": cannot write: unknown image format (use .png, .exr, .tif or .jpg)");
  const AtomicOutput probe(path);  // throws InputError for a missing or unwritable folder
}

std::vector<unsigned char> encode_image(const Image& image, const fs::path& path) {
  check_image_path(path);
  const bool exr = lower_extension(path) == ".exr";
  const Srgb8Pixels srgb8 = exr ? Srgb8Pixels() : encode_srgb8(image);
  return image_library().encode(path.string(), image.width, image.height,
                                exr ? nullptr : srgb8.data(),
                                exr ? &image.pixels.data()->x : nullptr);
}

Srgb8Pixels encode_srgb8(const Image& image) {
  static const SrgbEncoder encode;
  Srgb8Pixels pixels(image.pixels.size() * 3);
  tbb::parallel_for(0, image.height, [&](int y) {
    const std::size_t row = static_cast<std::size_t>(y) * image.width;
    for (std::size_t i = row; i < row + image.width; ++i)
      for (int k = 0; k < 3; ++k) pixels[3 * i + k] = encode(image.pixels[i][k]);
  });
  return pixels;
}

void write_image(const Image& image, const fs::path& path) {
  write_file_atomically(path, encode_image(image, path));
}

Image read_image(const fs::path& path) {
  const StoredImage stored = image_library().read(path.string());
  Image image(stored.width, stored.height);
  const int channels = stored.channels;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float* p = &stored.values[i * channels];
    const glm::vec3 c = channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]);
    image.pixels[i] = stored.floating_point ? c : srgb_to_linear(c);
  }
  return image;
}

void write_image_and_text(const Image& image, const std::filesystem::path& image_path,
                          std::string_view text, const std::filesystem::path& text_path) {
  AtomicOutput text_output(text_path);
  text_output.write(bytes_of(text));
  AtomicOutput image_output(image_path);
  image_output.write(encode_image(image, image_path));
  image_output.commit();
  try {
    text_output.commit();
  } catch (const InputError&) {
    std::error_code ec;
    std::filesystem::remove(image_path, ec);
    throw;
  }
}

}  // namespace skinray
