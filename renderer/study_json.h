// The statistics document of `skinray stats --json` and of the .json beside a compare still:
// one function so both use the same keys.
#pragma once

#include <span>

#include <nlohmann/json.hpp>

#include "renderer/facing.h"
#include "skinning/method_agreement.h"

#include "renderer/figures/compare_still.h"
#include "renderer/tracing/render_settings.h"
#include "scenes/character_request.h"
#include "skinning/angle_error.h"
#include "skinning/error_over_time.h"
#include "skinning/joint_error_stats.h"
#include "skinning/posing.h"

namespace skinray {

// {"model", "source", "animation", "time", "time_rule" (worst, bent, given, none), "warnings"
// (load_warnings), "skinning" ("lbs", "dqs"),
//  "vertices", "excluded_from_recomputed", "flat_shaded_parts", "flat_shaded_vertices" (left out of
//  every S), "smooth_missing_normals", "rest_normals" ("authored", "limit"), "limit_surface" (when
//  the limit surface is built: limit_surface_to_json), "methods": {"<name>": {"vs_exact": S,
//  "vs_recomputed": S, "vs_limit": S (when the posed character holds the limit normals),
//  "fallback_vertices": n}}}
// with S = {"count", "mean_deg", "rms_deg", "p95_deg", "p99_deg", "max_deg", "over5", "over15",
// "over30", "over90"}, for each method in `methods` (in that order; callers pass
// skinning_methods(loaded.skinning)).
// With morph targets (a node with morph weights), stats_to_json's "morph": {"weights": [{"node"
// (index), "name", "targets": [{"name" ("" when unnamed), "weight"}]}] at the posed time (overrides
// included), "normal_error": S of the morphed rest normals against the morphed surface's
// (CharacterErrorStats::morph_normal_error), null when no weight is active}.
nlohmann::ordered_json morph_to_json(const LoadedCharacter& loaded,
                                     const CharacterErrorStats& stats);

nlohmann::ordered_json stats_to_json(const LoadedCharacter& loaded, const PosedCharacter& posed,
                                     const CharacterErrorStats& stats,
                                     std::span<const NormalMethod> methods);

nlohmann::ordered_json angle_stats_to_json(const AngleErrorStats& stats);

// {"scheme": "loop", "parts", "vertices", "crease_edges", "excluded" (left out of vs_limit: the
// sum of "excluded_creased", "excluded_non_manifold", "excluded_degenerate"), "capped"}.
nlohmann::ordered_json limit_surface_to_json(const LimitSurfaceReport& report);

// The joints in the order given (joint_error_stats: worst first):
// [{"name", "index" (node index, -1: no node), "vertices" (the region's, flat-shaded ones too),
//   "methods": {"<name>": {"vs_exact": S, "vs_recomputed": S, "vs_limit": S (with the limit
//   reference)}}}], S as above.
nlohmann::ordered_json joints_to_json(std::span<const JointErrorStats> joints,
                                      std::span<const NormalMethod> methods);

// The whole document of `stats --json` (and of the report's stats.json): stats_to_json for every
// method, plus "scene", "resolution" (built-ins), "fallbacks", "dropped_gradient",
// "influences_per_vertex", "joints" / "over_time" when those are not empty, and add_agreement's
// keys of `agreement` (method_agreement of this pose, which the caller has made already).
nlohmann::ordered_json stats_document(const CharacterRequest& options,
                                      const LoadedCharacter& loaded,
                                      const PreparedCharacter& prepared,
                                      const PosedCharacter& posed, const CharacterErrorStats& stats,
                                      std::span<const JointErrorStats> joints,
                                      std::span<const TimeErrorStats> over_time,
                                      const MethodAgreement& agreement);

// [{"time" (seconds), "methods": {"<name>": {"vs_exact": S}}}], one entry per sample.
nlohmann::ordered_json over_time_to_json(std::span<const TimeErrorStats> over_time,
                                         std::span<const NormalMethod> methods);

// Adds to a statistics document "rigid_skin", "same_normals" ([["eq3", "blended"]]: the methods
// that give the same normals), "agreement" (agreement_note) and "flipped": {"<method>": [{"joint",
// "index", "vertices"}]} (where a method is more than 90 degrees from exact, most first).
void add_agreement(nlohmann::ordered_json& doc, const MethodAgreement& agreement,
                   const Character& character);

// add_agreement's "flipped": {"<method>": [{"joint", "index", "vertices"}]}.
nlohmann::ordered_json flipped_to_json(const MethodAgreement& agreement,
                                       const Character& character);

// One joint's visible error in a view: {"joint", "index", "visible_error" (degree-pixels above
// kVisibleErrorFloorDeg), "pixels", "pixels_over_5", "pixels_over_15", "pixels_over_90"}.
nlohmann::ordered_json visible_error_to_json(const JointVisibleError& joint,
                                             const Character& character);

// The close-up row's joint, region and errors: {"joint", "index", "region": {"lo", "hi"},
// "visible_vertices", "window": {"lo", "hi"} (the close-up's part of the full view's field,
// [0,1]^2), "visible_error", "pixels_over_5", "pixels_over_15", "pixels_over_90" (its share of
// the full view), "method", "p95_deg", "max_deg" (over its visible vertices), "methods":
// {"<name>": {"mean_deg", "p95_deg", "max_deg"}}, "candidates": [visible_error_to_json of every
// joint the full view sees, largest first]}; with a focus asked for and none found {"joint":
// null, "reason", "candidates"}; null without close-ups asked for. `origin`: the pose's
// (PosedCharacter::origin); the region is written in world space.
nlohmann::ordered_json focus_to_json(const CompareStill& still, const Character& character,
                                     glm::dvec3 origin);

// The .json beside a compare still (and the report's compare.json): stats_to_json for every
// method, plus "render": {"image", "panel_width", "panel_height", "size" ("auto"/"fixed"),
// "spp", "azimuth_deg", "facing" ({"rule" (auto, front, back, left, right), "side", "azimuth_deg",
// "front_azimuth_deg", "why"}, or null when --azimuth gave the azimuth), "error_max_deg" (the
// scale used), "error_max" ("auto" or the number asked for),
// "rigid_skin" (every vertex on one joint), "same_normals" ([["eq3", "blended"]]: the methods
// that give the same normals, one panel each group), "agreement" (the still's note of them, ""
// when none agree), "error_panels": [{"method", "reference" (exact, recomputed, limit),
// "pixel_max_deg", "pixel_mean_deg", "pixels_over_90" (flipped, hatched)}] (one per group),
// "focus" (focus_to_json),
// and with difference panels "diff_max" and "diff_panels": [{"method", "darkest", "brightest"}]}.
nlohmann::ordered_json compare_document(const LoadedCharacter& loaded, const PosedCharacter& posed,
                                        const CharacterErrorStats& stats, const CompareStill& still,
                                        const RenderSettings& settings, const std::string& image,
                                        const std::optional<FacingChoice>& facing = std::nullopt);

// One skinning model's pose and statistics (compare --skinning lbs,dqs); not owned.
struct SkinningStats {
  SkinningModel skinning = SkinningModel::kLinearBlend;
  const PosedCharacter* posed = nullptr;
  const CharacterErrorStats* stats = nullptr;
};

// The .json beside a compare still of several skinning models: "model", "source", "animation",
// "time", "time_rule", "warnings", "skinning": ["lbs", "dqs"], "skinnings": [stats_to_json of each
// model with its methods, plus "engine_method", "bounds": {"lo", "hi"} (the posed positions') and
// "error_panel": {"row", "method", "pixel_max_deg", "pixel_mean_deg"}], and "render": {"image",
// "panel_width", "panel_height", "size", "spp", "rows", "panels_per_row", "error_max_deg",
// "error_max"}.
nlohmann::ordered_json compare_skinnings_document(
    const LoadedCharacter& loaded, std::span<const SkinningStats> skinnings,
    const SkinningCompareStill& still, const RenderSettings& settings, const std::string& image,
    const std::optional<FacingChoice>& facing = std::nullopt);

}  // namespace skinray
