// The statistics document of `skinray stats --json` and of the .json beside a compare still:
// one function so both use the same keys.
#pragma once

#include <span>

#include <nlohmann/json.hpp>

#include "renderer/cli/character_options.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray::cli {

// {"model", "source", "animation", "time", "vertices", "excluded_from_recomputed",
//  "flat_shaded_parts", "flat_shaded_vertices" (left out of every S), "smooth_missing_normals",
//  "methods": {"<name>": {"vs_exact": S, "vs_recomputed": S, "fallback_vertices": n}}}
// with S = {"count", "mean_deg", "rms_deg", "p95_deg", "max_deg", "over5", "over15", "over30"},
// for each method in `methods` (in that order).
nlohmann::ordered_json stats_to_json(const LoadedCharacter& loaded, const PosedCharacter& posed,
                                     const CharacterErrorStats& stats,
                                     std::span<const NormalMethod> methods);

nlohmann::ordered_json angle_stats_to_json(const AngleErrorStats& stats);

}  // namespace skinray::cli
