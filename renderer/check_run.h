// Running the cases of a `skinray check` SPEC: each rendered through the renderer's calls as
// `render` (--bare) and `compare` make their images, compared with its expected image
// (renderer/images/image_compare.h), or made its expected image (--update).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "renderer/check_spec.h"
#include "renderer/images/image_compare.h"
#include "scenes/character_request.h"

namespace skinray {

struct CaseResult;

struct CheckOptions {
  bool update = false;               // rewrite the expected images that are missing or differ
  std::size_t max_memory_bytes = 0;  // each case's images (check_output_memory); 0: half of RAM
  std::filesystem::path out;         // where a failed case's render and difference images go
  float difference_scale = 8.0f;     // the amplified difference: |render - expected| x this
  // Called with each case's result as soon as it is known (in the order cases finish), so that
  // progress is seen, and kept, case by case.
  std::function<void(const CaseResult&)> on_case = {};
  // Called once per character the cases name (model or built-in scene), as it is first loaded
  // (its load warnings).
  std::function<void(const LoadedCharacter&)> on_loaded = {};
};

struct CaseResult {
  std::string name;
  std::string skinning;  // "lbs", "dqs", "lbs,dqs": the case's skinning model(s)
  bool passed = false;
  bool updated = false;  // --update wrote its expected image (it was missing or failed)
  ImageComparison comparison;
  std::string message;   // one line: what was compared, the figures, the files written
  double seconds = 0.0;  // rendering (shared work split between the cases) and comparing
};

// The cases in the SPEC's order. Cases of one character, animation and time share one Study
// (study.h: its loading, posing and Embree scene); shaded and error cases with the same settings
// share one trace. Throws InputError, before any case renders, for a case whose images do not
// fit in memory or whose character does not load, and for a file that cannot be written. A
// character that loads but cannot be posed or traced (InputError while rendering: a pose that
// overflows float, a scene too large to trace) fails its cases with the message; the other
// cases still run.
std::vector<CaseResult> run_check(const CheckSpec& spec, const CheckOptions& options);

}  // namespace skinray
