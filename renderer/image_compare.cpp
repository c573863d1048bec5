#include "renderer/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "renderer/image_output.h"
#include "scenes/atomic_file.h"
#include "skinning/input_error.h"

namespace skinray {

namespace fs = std::filesystem;

namespace {

OIIO::ROI rgb_of(const OIIO::ImageBuf& buffer) {
  OIIO::ROI rgb = buffer.roi();
  rgb.chbegin = 0, rgb.chend = 3;
  return rgb;
}

// Written by OpenImageIO to the temporary name, then renamed: whole or absent.
void write_buffer(const OIIO::ImageBuf& buffer, const fs::path& path) {
  AtomicOutput out(path);
  if (!buffer.write(out.temp_path().string(), OIIO::TypeDesc::UINT8))
    throw InputError(path.string() + ": cannot write: " + buffer.geterror());
  out.commit();
}

OIIO::ImageBuf amplified_difference(const OIIO::ImageBuf& render, const OIIO::ImageBuf& expected,
                                    float scale) {
  const OIIO::ImageBuf diff = OIIO::ImageBufAlgo::absdiff(render, expected, rgb_of(render));
  return OIIO::ImageBufAlgo::mul(diff, scale);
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

OIIO::ImageBuf srgb8_buffer(const Image& image) {
  // The codes themselves: OpenImageIO converts them to floats as it converts a file's.
  const std::vector<uint8_t> codes = encode_srgb8(image);
  OIIO::ImageBuf buffer(OIIO::ImageSpec(image.width, image.height, 3, OIIO::TypeDesc::UINT8));
  std::copy(codes.begin(), codes.end(), static_cast<uint8_t*>(buffer.localpixels()));
  return buffer;
}

OIIO::ImageBuf read_image_values(const fs::path& path) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path.string());
  if (!in) throw InputError(path.string() + ": cannot read: " + OIIO::geterror());
  OIIO::ImageSpec spec = in->spec();
  spec.set_format(OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf buffer(spec);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buffer.localpixels()))
    throw InputError(path.string() + ": cannot read: " + in->geterror());
  return buffer;
}

ImageComparison compare_images(const OIIO::ImageBuf& render, const OIIO::ImageBuf& expected,
                               const CompareThresholds& thresholds) {
  ImageComparison result;
  const OIIO::ImageSpec &sa = render.spec(), &sb = expected.spec();
  if (sa.width != sb.width || sa.height != sb.height || sa.nchannels < 3 || sb.nchannels < 3) {
    result.problem = "the render is " + std::to_string(sa.width) + "x" + std::to_string(sa.height) +
                     "x" + std::to_string(sa.nchannels) + ", the expected image " +
                     std::to_string(sb.width) + "x" + std::to_string(sb.height) + "x" +
                     std::to_string(sb.nchannels);
    return result;
  }
  const OIIO::ImageBufAlgo::CompareResults compared = OIIO::ImageBufAlgo::compare(
      render, expected, float(thresholds.fail), float(thresholds.fail), rgb_of(render));
  // (compared.error is also set when pixels fail, so it says nothing more: sizes are checked.)
  result.pixels = long(sa.width) * sa.height;
  result.failing_pixels = long(compared.nfail);
  result.max_error = compared.maxerror;
  result.mean_error = compared.meanerror;
  result.psnr = compared.PSNR;
  result.passed = result.failing_percent() <= thresholds.failpercent &&
                  result.max_error <= thresholds.hardfail &&
                  result.mean_error <= thresholds.meanfail;
  return result;
}

void write_amplified_difference(const OIIO::ImageBuf& render, const OIIO::ImageBuf& expected,
                                float scale, const fs::path& path) {
  write_buffer(amplified_difference(render, expected, scale), path);
}

void write_side_by_side(const OIIO::ImageBuf& render, const OIIO::ImageBuf& expected, float scale,
                        const fs::path& path) {
  const int w = render.spec().width, h = render.spec().height;
  OIIO::ImageBuf row(OIIO::ImageSpec(3 * w, h, 3, OIIO::TypeDesc::FLOAT));
  OIIO::ImageBufAlgo::zero(row);
  const OIIO::ROI rgb = rgb_of(render);
  OIIO::ImageBufAlgo::paste(row, 0, 0, 0, 0, expected, rgb);
  OIIO::ImageBufAlgo::paste(row, w, 0, 0, 0, render, rgb);
  OIIO::ImageBufAlgo::paste(row, 2 * w, 0, 0, 0, amplified_difference(render, expected, scale));
  write_buffer(row, path);
}

}  // namespace skinray
