#include "renderer/image_output.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <tbb/parallel_for.h>

#include "scenes/atomic_file.h"
#include "skinning/input_error.h"

namespace skinray {

namespace fs = std::filesystem;

OIIO::ImageBuf to_image_buf(const Image& image) {
  OIIO::ImageBuf buffer(OIIO::ImageSpec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT));
  buffer.set_pixels(OIIO::ROI(0, image.width, 0, image.height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT,
                    image.pixels.data());
  return buffer;
}

Image from_image_buf(const OIIO::ImageBuf& buffer) {
  const OIIO::ImageSpec& spec = buffer.spec();
  Image image(spec.width, spec.height);
  buffer.get_pixels(
      OIIO::ROI(spec.x, spec.x + spec.width, spec.y, spec.y + spec.height, 0, 1, 0, 3),
      OIIO::TypeDesc::FLOAT, image.pixels.data());
  return image;
}

namespace {

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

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
  const std::string ext = lower_extension(path);
  const bool exr = ext == ".exr";
  OIIO::ImageSpec spec(image.width, image.height, 3,
                       exr ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", exr ? "Linear" : "sRGB");
  spec.attribute("Software", "skinray");
  // zlib level 1: about a quarter larger than the default 6, several times faster to write.
  if (ext == ".png") spec.attribute("png:compressionLevel", 1);
  // Encoded in memory: OpenImageIO's PNG writer, for one, reports no error when the disk fills,
  // so the bytes are written to the file by AtomicOutput, which checks every write.
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  auto out = OIIO::ImageOutput::create(path.string(), &proxy);
  if (!out) throw InputError(path.string() + ": cannot encode: " + OIIO::geterror());
  bool ok = out->open(path.string(), spec);
  if (ok && exr) {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  } else if (ok) {
    const std::vector<uint8_t> pixels = encode_srgb8(image);
    ok = out->write_image(OIIO::TypeDesc::UINT8, pixels.data());
  }
  if (!ok || !out->close()) throw InputError(path.string() + ": cannot encode: " + out->geterror());
  return bytes;
}

std::vector<uint8_t> encode_srgb8(const Image& image) {
  static const SrgbEncoder encode;
  std::vector<uint8_t> pixels(image.pixels.size() * 3);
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
  // ImageInput, not ImageBuf: an ImageBuf reads through OpenImageIO's shared cache, which
  // serves stale pixels for a file that was rewritten in the same process.
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path.string());
  if (!in) throw InputError(path.string() + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  Image image(spec.width, spec.height);
  const int channels = spec.nchannels;
  const bool linear = spec.format.is_floating_point();
  std::vector<float> pixels(std::size_t(image.width) * image.height * channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw InputError(path.string() + ": cannot read image: " + in->geterror());
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float* p = &pixels[i * channels];
    glm::vec3 c = channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]);
    image.pixels[i] = linear ? c : srgb_to_linear(c);
  }
  return image;
}

}  // namespace skinray
