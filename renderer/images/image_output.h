// Writing images by file extension through OpenImageIO (the image module, image_library.h),
// whole or not at all (AtomicOutput).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "renderer/images/image.h"

namespace skinray {

// Writes linear RGB `image` to `path`; the format follows the extension: .exr keeps linear
// half floats; .png, .tif/.tiff, .jpg/.jpeg are 8-bit sRGB. The file is encoded in memory and
// written through AtomicOutput (checked writes, flushed, renamed), so a failure at any byte
// leaves nothing new under `path`. Throws InputError naming the path for an unknown extension,
// a missing or unwritable folder, or a failed write (with the cause, e.g. a full disk).
void write_image(const Image& image, const std::filesystem::path& path);

// An image and the text that goes with it (a still's JSON) appear together or not at all: both
// are written whole to their temporary names first, then renamed, the text last; should that
// rename fail, the new image is taken away again. Throws InputError as write_image does.
void write_image_and_text(const Image& image, const std::filesystem::path& image_path,
                          std::string_view text, const std::filesystem::path& text_path);

// The bytes of the file write_image writes (format by the extension of `path`).
std::vector<unsigned char> encode_image(const Image& image, const std::filesystem::path& path);

// Interleaved 8-bit codes, on huge pages as an Image's pixels are.
using Srgb8Pixels = std::vector<uint8_t, HugePageAllocator<uint8_t>>;

// Linear RGB to interleaved 8-bit sRGB, rounded to nearest as OpenImageIO converts.
Srgb8Pixels encode_srgb8(const Image& image);

// The checks write_image makes before writing (known extension, existing writable folder), for
// commands to fail before the work rather than after. Throws InputError naming the path.
void check_image_path(const std::filesystem::path& path);

// Reads any OpenImageIO format as linear RGB (8-bit files are taken as sRGB). Throws InputError.
Image read_image(const std::filesystem::path& path);

}  // namespace skinray
