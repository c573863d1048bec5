// The image module (libskinray_images.so): ImageLibrary through OpenImageIO. The only file that
// includes OpenImageIO's headers; built as a module of its own, loaded by image_library.cpp.
#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/sysutil.h>

#include "renderer/images/image_library.h"
#include "skinning/base/input_error.h"

namespace skinray {
namespace {

constexpr const char* kFont = "DejaVuSans";

// The file OpenImageIO 2.4 takes for a font name: the name, then the name + ".ttf", searched
// in the current folder and then recursively in its font folders, in its order. OpenImageIO
// searches on every call (about 1.3 ms; drawing a caption takes 0.15), so the module searches
// once, the same way, and passes the file. Empty when there is none (text is then skipped).
std::string resolve_font(const std::string& name) {
  std::vector<std::string> dirs;
  const auto add_env = [&](const char* variable, std::initializer_list<const char*> subdirs) {
    const std::string root = OIIO::Sysutil::getenv(variable);
    if (!root.empty())
      for (const char* sub : subdirs) dirs.push_back(root + sub);
  };
  add_env("HOME", {"/fonts", "/Fonts", "/Library/Fonts"});
  add_env("SystemRoot", {"/Fonts"});
  for (const char* dir : {"/usr/share/fonts", "/Library/Fonts", "C:/Windows/Fonts",
                          "/usr/local/share/fonts", "/opt/local/share/fonts"}) {
    dirs.emplace_back(dir);
    dirs.push_back(std::string(dir) + "/OpenImageIO");
  }
  for (const char* variable : {"OpenImageIO_ROOT", "OPENIMAGEIO_ROOT_DIR", "OPENIMAGEIOHOME"})
    add_env(variable, {"/fonts", "/share/fonts/OpenImageIO"});
  const std::string program = OIIO::Sysutil::this_program_path();
  if (!program.empty()) {
    const std::string root = OIIO::Filesystem::parent_path(OIIO::Filesystem::parent_path(program));
    dirs.push_back(root + "/fonts");
    dirs.push_back(root + "/share/fonts/OpenImageIO");
  }
  for (const char* extension : {"", ".ttf", ".pfa", ".pfb"}) {
    std::string file = OIIO::Filesystem::searchpath_find(name + extension, dirs, true, true);
    if (!file.empty()) return file;
  }
  return {};
}

OIIO::ImageBuf wrap(const StoredImage& image) {
  // Wraps the caller's values (no copy); the buffer is only read.
  return OIIO::ImageBuf(
      OIIO::ImageSpec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT),
      const_cast<float*>(image.values.data()));
}

class OiioImageLibrary final : public ImageLibrary {
 public:
  OiioImageLibrary() : font_(resolve_font(kFont)) {}

  std::vector<unsigned char> encode(const std::string& file_name, int width, int height,
                                    const uint8_t* srgb8, const float* linear) override {
    const bool exr = lower_extension(file_name) == ".exr";
    OIIO::ImageSpec spec(width, height, 3, exr ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", exr ? "Linear" : "sRGB");
    spec.attribute("Software", "skinray");
    // zlib level 1: about a quarter larger than the default 6, several times faster to write;
    // and the "up" row filter alone (an int: a string is ignored): libpng's default tries all
    // five filters on every row, which costs three times the deflate for 1% smaller files.
    if (lower_extension(file_name) == ".png") {
      spec.attribute("png:compressionLevel", 1);
      spec.attribute("png:filter", 0x20);  // PNG_FILTER_UP
    }
    // In memory: OpenImageIO's PNG writer, for one, reports no error when the disk fills, so
    // the caller writes the bytes through AtomicOutput, which checks every write.
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    auto out = OIIO::ImageOutput::create(file_name, &proxy);
    if (!out) throw InputError(file_name + ": cannot encode: " + OIIO::geterror());
    if (exr ? !linear : !srgb8)
      throw InputError(file_name + ": cannot encode: " +
                       (exr ? "EXR takes linear floats" : "8-bit codes are needed"));
    bool ok = out->open(file_name, spec);
    if (ok && exr)
      ok = out->write_image(OIIO::TypeDesc::FLOAT, linear);
    else if (ok)
      ok = out->write_image(OIIO::TypeDesc::UINT8, srgb8);
    if (!ok || !out->close()) throw InputError(file_name + ": cannot encode: " + out->geterror());
    return bytes;
  }

  static std::unique_ptr<OIIO::ImageInput> open(const std::string& path) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
    if (!in) throw InputError(path + ": cannot read image: " + OIIO::geterror());
    return in;
  }
  static StoredImage header_of(const OIIO::ImageSpec& spec) {
    StoredImage image;
    image.width = spec.width, image.height = spec.height, image.channels = spec.nchannels;
    image.floating_point = spec.format.is_floating_point();
    return image;
  }

  StoredImage read(const std::string& path, std::size_t max_bytes) override {
    std::unique_ptr<OIIO::ImageInput> in = open(path);
    const OIIO::ImageSpec& spec = in->spec();
    StoredImage image = header_of(spec);
    const std::size_t values = std::size_t(spec.width) * std::size_t(spec.height) * spec.nchannels;
    if (max_bytes > 0 && values > max_bytes / sizeof(float))
      throw InputError(
          path + ": its " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
          " pixels need " + std::to_string((values * sizeof(float)) >> 20) +
          " MB to decode, more than " + std::to_string(max_bytes >> 20) + " MB (--max-memory-mb)");
    image.values.resize(values);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.values.data()))
      throw InputError(path + ": cannot read image: " + in->geterror());
    return image;
  }

  StoredImage read_header(const std::string& path) override {
    return header_of(open(path)->spec());
  }

  int text_width(std::string_view text, int size) override {
    if (font_.empty()) return -1;
    const OIIO::ROI roi = OIIO::ImageBufAlgo::text_size(text, size, font_);
    return roi.defined() ? roi.width() : -1;
  }

  void draw_text(float* rgb, int width, int height, int x, int baseline, std::string_view text,
                 int size, TextAlign align) override {
    OIIO::ImageBuf buffer(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT), rgb);
    const float white[3] = {1.0f, 1.0f, 1.0f};
    const auto align_x = align == TextAlign::kLeft     ? OIIO::ImageBufAlgo::TextAlignX::Left
                         : align == TextAlign::kCenter ? OIIO::ImageBufAlgo::TextAlignX::Center
                                                       : OIIO::ImageBufAlgo::TextAlignX::Right;
    if (font_.empty()) return;
    OIIO::ImageBufAlgo::render_text(buffer, x, baseline, text, size, font_, white, align_x,
                                    OIIO::ImageBufAlgo::TextAlignY::Baseline);
  }

  ImageDifference compare(const StoredImage& a, const StoredImage& b, float threshold) override {
    const OIIO::ImageBuf buffer_a = wrap(a), buffer_b = wrap(b);
    OIIO::ROI rgb = buffer_a.roi();
    rgb.chbegin = 0, rgb.chend = 3;
    const OIIO::ImageBufAlgo::CompareResults compared =
        OIIO::ImageBufAlgo::compare(buffer_a, buffer_b, threshold, threshold, rgb);
    return {long(compared.nfail), compared.maxerror, compared.meanerror, compared.PSNR};
  }

 private:
  std::string font_;  // the font file, resolved once (resolve_font)
};

}  // namespace
}  // namespace skinray

// The module's entry points (image_library.cpp looks them up by these names).
extern "C" __attribute__((visibility("default"))) int skinray_image_library_version() {
  return skinray::kImageLibraryVersion;
}
extern "C" __attribute__((visibility("default"))) skinray::ImageLibrary* skinray_image_library() {
  static skinray::OiioImageLibrary library;
  return &library;
}
