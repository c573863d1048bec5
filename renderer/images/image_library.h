// Everything skinray asks of OpenImageIO at run time, behind a narrow interface of the project's
// own.
//
// Debian's OpenImageIO pulls in about 260 shared libraries (GDAL, OpenCV, GStreamer...) and
// costs 0.25-0.4 s to load. So it is linked into a module of its own (libskinray_images.so,
// image_library_oiio.cpp) that is loaded with dlopen the first time an image is needed:
// commands that read or write no image (info, stats, pose, --help) never load it, and commands
// that make images call preload_image_library() first, so that loading runs on a background
// thread while they load, pose and trace. Only project types cross the interface; errors
// cross it as InputError.
#pragma once

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace skinray {

// An image file's values as stored: 8-bit codes as code / 255, floats as they are.
struct StoredImage {
  int width = 0, height = 0, channels = 0;
  bool floating_point = false;  // stored as floats (EXR, float TIFF): linear values
  std::vector<float> values;    // interleaved, row-major, top row first
};

// OpenImageIO's ImageBufAlgo::compare of two images' first three channels.
struct ImageDifference {
  long failing_pixels = 0;  // pixels with a channel differing by more than the threshold
  double max_error = 0.0, mean_error = 0.0;
  double psnr = 0.0;  // dB; infinite for identical images
};

enum class TextAlign { kLeft, kCenter, kRight };

// Raised whenever ImageLibrary changes: the loader refuses a module built from another version.
inline constexpr int kImageLibraryVersion = 1;

// A file name's extension in lower case (".png"): what picks the format, on both sides of the
// interface.
inline std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Stored values (0..1) back to the 8-bit codes they are, rounded to nearest as OpenImageIO
// converts; NaN gives 0.
inline uint8_t stored_to_code(float value) {
  if (!(value > 0.0f)) return 0;
  return value >= 1.0f ? 255 : static_cast<uint8_t>(value * 255.0f + 0.5f);
}

class ImageLibrary {
 public:
  virtual ~ImageLibrary() = default;

  // The bytes of an image file, encoded in memory; the format follows the extension of
  // `file_name` (.png zlib level 1, .tif/.tiff, .jpg/.jpeg: 8-bit sRGB `srgb8`; .exr: half
  // floats of `linear`). Exactly one of the two pixel arrays is given (width * height * 3
  // values). Throws InputError naming `file_name`.
  virtual std::vector<unsigned char> encode(const std::string& file_name, int width, int height,
                                            const uint8_t* srgb8, const float* linear) = 0;

  // The first subimage of any format OpenImageIO reads, straight from the file (not through
  // its image cache, which serves a stale copy of a file rewritten in the same process).
  // Throws InputError naming the file, and (before decoding) when its pixels as floats would
  // need more than `max_bytes` (0: no limit).
  virtual StoredImage read(const std::string& path, std::size_t max_bytes = 0) = 0;
  // Its size and channels from the header alone (StoredImage::values empty). Throws InputError.
  virtual StoredImage read_header(const std::string& path) = 0;

  // Text in DejaVu Sans at `size` pixels: its width (-1 when the font is missing), and drawn
  // in white on interleaved linear RGB floats with its baseline at `baseline`.
  virtual int text_width(std::string_view text, int size) = 0;
  virtual void draw_text(float* rgb, int width, int height, int x, int baseline,
                         std::string_view text, int size, TextAlign align) = 0;

  // ImageBufAlgo::compare over RGB; `a` and `b` have the same size and at least 3 channels.
  virtual ImageDifference compare(const StoredImage& a, const StoredImage& b, float threshold) = 0;
};

// Starts loading the module on a background thread, once per process; later calls return at
// once. Commands that will write images call it first thing; it throws std::runtime_error at
// once when the module file is missing, rather than after the work.
void preload_image_library();

// Whether the load has ended (loaded or failed). While it runs, creating a thread waits for it:
// glibc holds its thread-local storage lock through dlopen. A load not begun yet is started
// here, without preload_image_library()'s checks (the CLI always preloads).
bool image_library_loaded();

// The module's interface, waiting for (or starting) the load. Throws std::runtime_error naming
// the module when it cannot be loaded. The module stays loaded until the process exits.
ImageLibrary& image_library();

}  // namespace skinray
