#include "tests/golden/golden_compare.h"

#include <cstdlib>
#include <cstring>

#include "skinning/base/input_error.h"

namespace skinray::golden {

namespace fs = std::filesystem;

bool updating_goldens() {
  const char* value = std::getenv("SKINRAY_UPDATE_GOLDENS");
  return value && std::strcmp(value, "1") == 0;
}

GoldenResult compare_png(const fs::path& render, const fs::path& golden, const fs::path& diff_path,
                         const CompareThresholds& thresholds) {
  GoldenResult result;
  StoredImage a, b;
  try {
    a = read_image_values(render);
  } catch (const InputError& e) {
    result.message = e.what();
    return result;
  }
  try {
    b = read_image_values(golden);
  } catch (const InputError& e) {
    result.message = std::string(e.what()) + " (the golden); the render is " + render.string() +
                     "; to create goldens see tests/golden/README.md (SKINRAY_UPDATE_GOLDENS=1)";
    return result;
  }
  const ImageComparison compared = compare_images(a, b, thresholds);
  result.passed = compared.passed;
  result.failing_pixels = compared.failing_pixels;
  result.max_error = compared.max_error;
  result.mean_error = compared.mean_error;
  result.message = compared.summary(thresholds);
  if (!result.passed && compared.problem.empty() && !diff_path.empty()) {
    write_amplified_difference(a, b, 8.0f, diff_path);
    result.message = "render " + render.string() + " differs from golden " + golden.string() +
                     ": " + result.message + "; diff (x8): " + diff_path.string() +
                     "; if the change is intended, regenerate (tests/golden/README.md)";
  }
  return result;
}

}  // namespace skinray::golden
