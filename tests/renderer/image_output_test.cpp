// Image files: formats by extension, values round-trip, failures leave nothing behind.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <tbb/global_control.h>

#include "renderer/images/colormap.h"
#include "renderer/images/image_library.h"
#include "renderer/images/image_output.h"
#include "skinning/character.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::path(SKINRAY_BINARY_DIR) / "renderer_test_output" / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

Image gradient_image() {
  Image image(17, 9);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) image.at(x, y) = glm::vec3(x / 16.0f, y / 8.0f, 0.25f);
  return image;
}

// preload_image_library() holds TBB to one thread fewer while the module loads (the load is what
// every image waits for): the thread is given back when the load ends. (CTest runs each test in
// a process of its own, so the preload here is the one that starts the load; on one core there
// is nothing to hold back.)
TEST(ImageLibrary, PreloadGivesTheLoadingThreadItsCoreBackOnceLoaded) {
  using tbb::global_control;
  const std::size_t threads = global_control::active_value(global_control::max_allowed_parallelism);
  preload_image_library();
  (void)image_library();
  EXPECT_TRUE(image_library_loaded());
  EXPECT_EQ(global_control::active_value(global_control::max_allowed_parallelism), threads);
}

TEST(ImageOutput, PngStoresSrgbAndExrStoresLinear) {
  const fs::path folder = fresh_folder("formats");
  const Image image = gradient_image();
  for (const char* name : {"a.png", "a.exr", "a.tif", "a.jpg"}) {
    write_image(image, folder / name);
    ASSERT_TRUE(fs::exists(folder / name)) << name;
  }
  const Image png = read_image(folder / "a.png");
  const Image exr = read_image(folder / "a.exr");
  ASSERT_EQ(png.width, 17);
  ASSERT_EQ(png.height, 9);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      // 8-bit sRGB: within half a code value after encoding.
      EXPECT_NEAR(linear_to_srgb(png.pixels[i][k]), linear_to_srgb(image.pixels[i][k]),
                  0.5f / 255.0f + 1e-6f);
      EXPECT_NEAR(exr.pixels[i][k], image.pixels[i][k], 1e-3f);  // half float
    }
  // Nothing else (no temporary file) is left in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 4);
}

TEST(ImageOutput, UnwritablePathIsInputErrorAndLeavesNoFile) {
  const fs::path folder = fresh_folder("unwritable");
  const Image image = gradient_image();
  EXPECT_THROW(write_image(image, folder / "missing" / "a.png"), InputError);
  EXPECT_FALSE(fs::exists(folder / "missing"));
  // A path through a regular file.
  std::ofstream(folder / "file.txt") << "x";
  EXPECT_THROW(write_image(image, folder / "file.txt" / "a.png"), InputError);
  // The final name is a folder: the write succeeds, the rename fails, the temporary goes.
  fs::create_directory(folder / "taken.png");
  try {
    write_image(image, folder / "taken.png");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("taken.png"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(folder / "taken.png"));
  EXPECT_THROW(write_image(image, folder / "a.bmpx"), InputError);
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 2);
}

TEST(Colormap, IsViridisInLinearRgb) {
  const Colormap viridis;
  // matplotlib's viridis, sRGB: 0 -> #440154, 0.5 -> #21918c, 1 -> #fde725.
  auto expect = [&](float t, int r, int g, int b) {
    const glm::vec3 c = linear_to_srgb(viridis(t));
    EXPECT_NEAR(c.x * 255.0f, r, 3.0f) << t;
    EXPECT_NEAR(c.y * 255.0f, g, 3.0f) << t;
    EXPECT_NEAR(c.z * 255.0f, b, 3.0f) << t;
  };
  expect(0.0f, 0x44, 0x01, 0x54);
  expect(0.5f, 0x21, 0x91, 0x8c);
  expect(1.0f, 0xfd, 0xe7, 0x25);
  expect(2.0f, 0xfd, 0xe7, 0x25);  // clamped
  expect(NAN, 0x44, 0x01, 0x54);
  // Luminance rises monotonically (a perceptual map).
  float previous = -1.0f;
  for (int i = 0; i <= 20; ++i) {
    const glm::vec3 c = viridis(i / 20.0f);
    const float luminance = 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
    EXPECT_GT(luminance, previous);
    previous = luminance;
  }
}

}  // namespace
}  // namespace skinray

namespace skinray {
namespace {

// A file's stored values back to its codes: every code survives code / 255 (as OpenImageIO
// reads it), halves round up, NaN and out-of-range values clamp.
TEST(ImageOutput, StoredValuesGoBackToTheirCodes) {
  for (int code = 0; code <= 255; ++code)
    EXPECT_EQ(stored_to_code(code * (1.0f / 255.0f)), code) << code;
  EXPECT_EQ(stored_to_code(10.5f / 255.0f), 11);
  EXPECT_EQ(stored_to_code(10.49f / 255.0f), 10);
  EXPECT_EQ(stored_to_code(std::nanf("")), 0);
  EXPECT_EQ(stored_to_code(-1.0f), 0);
  EXPECT_EQ(stored_to_code(7.0f), 255);
}

}  // namespace
}  // namespace skinray
