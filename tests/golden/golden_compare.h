// The golden tests' use of the renderer's comparison (renderer/images/image_compare.h, the one
// `skinray check` uses): two PNG files on disk compared, with a message that says how to
// regenerate goldens on purpose (SKINRAY_UPDATE_GOLDENS=1; see tests/golden/README.md).
#pragma once

#include <filesystem>
#include <string>

#include "renderer/images/image_compare.h"

namespace skinray::golden {

struct GoldenResult {
  bool passed = false;
  std::string message;  // what was compared and, on failure, where the render and diff are
  long failing_pixels = 0;
  double max_error = 0.0, mean_error = 0.0;
};

// True when SKINRAY_UPDATE_GOLDENS is set to 1.
bool updating_goldens();

// `render` compared with `golden` (never updating). On failure a diff image
// (|render - golden| x 8) is written to `diff_path` (unless empty) and named in the message.
GoldenResult compare_png(const std::filesystem::path& render, const std::filesystem::path& golden,
                         const std::filesystem::path& diff_path,
                         const CompareThresholds& thresholds = {});

}  // namespace skinray::golden
