#include "renderer/image_output.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <OpenImageIO/imagebufalgo.h>

#include "renderer/atomic_file.h"
#include "skinning/character.h"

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

// Linear float to 8-bit sRGB by table: 2^16 steps over [0, 1] resolve the steep start of the
// curve (slope 12.92) to well under a code value; rounding as lround(255 * srgb(c)).
class SrgbEncoder {
 public:
  SrgbEncoder() : table_(kSteps + 1) {
    for (int i = 0; i <= kSteps; ++i)
      table_[i] = uint8_t(std::lround(255.0f * linear_to_srgb(float(i) / kSteps)));
  }
  uint8_t operator()(float c) const {
    if (!(c > 0.0f)) return table_[0];  // also NaN
    return c >= 1.0f ? table_[kSteps] : table_[int(c * kSteps + 0.5f)];
  }

 private:
  static constexpr int kSteps = 65536;
  std::vector<uint8_t> table_;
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

void write_image(const Image& image, const fs::path& path) {
  check_image_path(path);
  const std::string ext = lower_extension(path);
  const bool exr = ext == ".exr";
  AtomicOutput output(path);

  OIIO::ImageSpec spec(image.width, image.height, 3,
                       exr ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", exr ? "Linear" : "sRGB");
  spec.attribute("Software", "skinray");
  // zlib level 1: about a quarter larger than the default 6, several times faster to write.
  if (ext == ".png") spec.attribute("png:compressionLevel", 1);
  auto out = OIIO::ImageOutput::create(output.temp_path().string());
  if (!out) throw InputError(path.string() + ": cannot write: " + OIIO::geterror());
  bool ok = out->open(output.temp_path().string(), spec);
  if (ok && exr) {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  } else if (ok) {
    static const SrgbEncoder encode;
    std::vector<uint8_t> pixels(image.pixels.size() * 3);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      for (int k = 0; k < 3; ++k) pixels[3 * i + k] = encode(image.pixels[i][k]);
    ok = out->write_image(OIIO::TypeDesc::UINT8, pixels.data());
  }
  if (!ok || !out->close()) throw InputError(path.string() + ": cannot write: " + out->geterror());
  output.commit();
}

Image read_image(const fs::path& path) {
  OIIO::ImageBuf buffer(path.string());
  if (!buffer.read(0, 0, true, OIIO::TypeDesc::FLOAT))
    throw InputError(path.string() + ": cannot read image: " + buffer.geterror());
  Image image(buffer.spec().width, buffer.spec().height);
  const int channels = buffer.nchannels();
  const bool linear = buffer.nativespec().format.is_floating_point();
  std::vector<float> pixels(std::size_t(image.width) * image.height * channels);
  buffer.get_pixels(buffer.roi(), OIIO::TypeDesc::FLOAT, pixels.data());
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float* p = &pixels[i * channels];
    glm::vec3 c = channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]);
    image.pixels[i] = linear ? c : srgb_to_linear(c);
  }
  return image;
}

}  // namespace skinray
