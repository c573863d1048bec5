// Comparing a render with a committed golden PNG (OpenImageIO ImageBufAlgo::compare), and
// regenerating goldens on purpose (SKINRAY_UPDATE_GOLDENS=1; see tests/golden/README.md).
#pragma once

#include <filesystem>
#include <string>

#include "renderer/image.h"

namespace skinray::golden {

// A pixel fails when any channel differs by more than `pixel_threshold` (8-bit sRGB as
// written); the comparison fails when more than `max_failing_share` of the pixels fail, or
// when the mean difference over all channels exceeds `max_mean_error` (a faint change
// everywhere, below the pixel threshold). The defaults let a handful of silhouette pixels flip
// (Embree's SSE and AVX kernels differ in the last bits) and catch any visible change.
struct GoldenTolerance {
  float pixel_threshold = 3.0f / 255.0f;
  double max_failing_share = 0.001;
  double max_mean_error = 1.5 / 255.0;
};

struct GoldenResult {
  bool passed = false;
  bool updated = false;  // SKINRAY_UPDATE_GOLDENS: the golden was (re)written from the render
  std::string message;   // what was compared and, on failure, where the render and diff are
  long failing_pixels = 0;
  double max_error = 0.0, mean_error = 0.0;
};

// True when SKINRAY_UPDATE_GOLDENS is set to 1.
bool updating_goldens();

// The render as the 8-bit PNG it would be committed as, compared with `golden`. On failure the
// render (NAME.png) and a diff image (NAME.diff.png: |render - golden| x 8) are left in
// `output_folder` and named in the message; on success nothing is left there. When
// updating_goldens(), the render replaces the golden instead (the result passes, `updated`).
GoldenResult check_golden(const Image& render, const std::filesystem::path& golden,
                          const std::filesystem::path& output_folder,
                          const GoldenTolerance& tolerance = {});

// The same for two PNG files already on disk (no update); `render` is kept.
GoldenResult compare_png(const std::filesystem::path& render, const std::filesystem::path& golden,
                         const std::filesystem::path& diff_path,
                         const GoldenTolerance& tolerance = {});

}  // namespace skinray::golden
