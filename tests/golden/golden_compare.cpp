#include "tests/golden/golden_compare.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <system_error>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "renderer/image_output.h"

namespace skinray::golden {

namespace fs = std::filesystem;

bool updating_goldens() {
  const char* value = std::getenv("SKINRAY_UPDATE_GOLDENS");
  return value && std::strcmp(value, "1") == 0;
}

namespace {

std::string describe(const GoldenResult& r, long pixels, const GoldenTolerance& t) {
  char text[320];
  std::snprintf(text, sizeof text,
                "%ld of %ld pixels (%.3f%%) off by more than %.1f/255 (allowed %.3f%%); max "
                "error %.1f/255, mean %.3f/255 (allowed %.3f/255)",
                r.failing_pixels, pixels, 100.0 * r.failing_pixels / double(pixels),
                t.pixel_threshold * 255.0, 100.0 * t.max_failing_share, r.max_error * 255.0,
                r.mean_error * 255.0, t.max_mean_error * 255.0);
  return text;
}

// Reads straight from the file: an ImageBuf constructed from a file name goes through the shared
// ImageCache, which keeps serving an old copy of a file rewritten in the same process.
bool read_float(const fs::path& path, OIIO::ImageBuf& buffer, std::string& error) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path.string());
  if (!in) {
    error = OIIO::geterror();
    return false;
  }
  OIIO::ImageSpec spec = in->spec();
  spec.set_format(OIIO::TypeDesc::FLOAT);
  buffer.reset(spec);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buffer.localpixels())) {
    error = in->geterror();
    return false;
  }
  return true;
}

}  // namespace

GoldenResult compare_png(const fs::path& render, const fs::path& golden, const fs::path& diff_path,
                         const GoldenTolerance& tolerance) {
  GoldenResult result;
  OIIO::ImageBuf a, b;
  std::string error;
  if (!read_float(render, a, error)) {
    result.message = render.string() + ": cannot read: " + error;
    return result;
  }
  if (!read_float(golden, b, error)) {
    result.message = golden.string() + ": cannot read the golden (" + error + "); the render is " +
                     render.string() +
                     "; to create goldens see tests/golden/README.md (SKINRAY_UPDATE_GOLDENS=1)";
    return result;
  }
  const OIIO::ImageSpec &sa = a.spec(), &sb = b.spec();
  if (sa.width != sb.width || sa.height != sb.height || sa.nchannels < 3 || sb.nchannels < 3) {
    result.message = render.string() + " is " + std::to_string(sa.width) + "x" +
                     std::to_string(sa.height) + "x" + std::to_string(sa.nchannels) +
                     ", the golden " + golden.string() + " is " + std::to_string(sb.width) + "x" +
                     std::to_string(sb.height) + "x" + std::to_string(sb.nchannels);
    return result;
  }
  OIIO::ROI rgb = a.roi();
  rgb.chbegin = 0, rgb.chend = 3;
  // Half a code value above the threshold: 8-bit values differ by whole codes.
  const float fail = tolerance.pixel_threshold + 0.5f / 255.0f;
  const OIIO::ImageBufAlgo::CompareResults compared =
      OIIO::ImageBufAlgo::compare(a, b, fail, fail, rgb);
  // (compared.error is also set when pixels fail, so it says nothing more: sizes are checked.)
  result.failing_pixels = long(compared.nfail);
  result.max_error = compared.maxerror;
  result.mean_error = compared.meanerror;
  const long pixels = long(sa.width) * sa.height;
  result.passed = double(result.failing_pixels) <= tolerance.max_failing_share * pixels &&
                  result.mean_error <= tolerance.max_mean_error;
  result.message = describe(result, pixels, tolerance);
  if (!result.passed && !diff_path.empty()) {
    OIIO::ImageBuf diff = OIIO::ImageBufAlgo::absdiff(a, b, rgb);
    diff = OIIO::ImageBufAlgo::mul(diff, 8.0f);
    diff.write(diff_path.string(), OIIO::TypeDesc::UINT8);
    result.message = "render " + render.string() + " differs from golden " + golden.string() +
                     ": " + result.message + "; diff (x8): " + diff_path.string() +
                     "; if the change is intended, regenerate (tests/golden/README.md)";
  }
  return result;
}

GoldenResult check_golden(const Image& render, const fs::path& golden,
                          const fs::path& output_folder, const GoldenTolerance& tolerance) {
  const std::string name = golden.stem().string();
  fs::create_directories(output_folder);
  const fs::path render_path = output_folder / (name + ".png");
  const fs::path diff_path = output_folder / (name + ".diff.png");
  std::error_code ec;
  fs::remove(diff_path, ec);
  write_image(render, render_path);
  if (updating_goldens()) {
    fs::create_directories(golden.parent_path());
    fs::copy_file(render_path, golden, fs::copy_options::overwrite_existing);
    fs::remove(render_path, ec);
    GoldenResult result;
    result.passed = result.updated = true;
    result.message = "updated " + golden.string();
    return result;
  }
  GoldenResult result = compare_png(render_path, golden, diff_path, tolerance);
  if (result.passed) fs::remove(render_path, ec);
  return result;
}

}  // namespace skinray::golden
