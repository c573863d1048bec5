// `skinray stats`: how far each normal method is from the exact one and from the posed mesh's
// own normals, as an aligned table or as JSON with stable keys.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/stats_json.h"
#include "renderer/parallel.h"
#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

struct StatsOptions {
  CharacterOptions character;
  bool json = false;
};

// Rest preparation figures summed over the parts.
void print_table(const char* title, const std::array<AngleErrorStats, kMethodCount>& stats) {
  std::printf("\n%s\n", title);
  std::printf("  %-11s %9s %9s %9s %9s %7s %7s %7s\n", "method", "mean", "rms", "p95", "max", ">5",
              ">15", ">30");
  for (NormalMethod method : kAllMethods) {
    const AngleErrorStats& s = stats[method_index(method)];
    std::printf("  %-11s %9.4f %9.4f %9.4f %9.4f %6.2f%% %6.2f%% %6.2f%%\n",
                std::string(method_name(method)).c_str(), s.mean_deg, s.rms_deg, s.p95_deg,
                s.max_deg, 100.0 * s.over5, 100.0 * s.over15, 100.0 * s.over30);
  }
}

void run_stats(const StatsOptions& options) {
  const LoadedCharacter loaded = load_character(options.character);
  const Character& character = loaded.character;
  const PreparedCharacter prepared = prepare_character(character, loaded.prepare_options);
  const PosedCharacter posed =
      pose_at(prepared, loaded.animation, loaded.time, kAllMethods, tbb_ranges());
  const CharacterErrorStats stats = character_error_stats(prepared, posed, kAllMethods);
  PrepareTotals totals;
  for (const PreparedMesh& part : prepared.parts) totals.add(part.report);
  const bool builtin = options.character.model.empty();

  if (options.json) {
    nlohmann::ordered_json doc = stats_to_json(loaded, posed, stats, kAllMethods);
    doc["scene"] = loaded.label;
    if (builtin)
      doc["resolution"] = options.character.resolution > 0 ? options.character.resolution
                                                           : kDefaultBuiltinResolution;
    nlohmann::ordered_json fallbacks = nlohmann::ordered_json::object();
    for (NormalMethod method : kAllMethods)
      fallbacks[std::string(method_name(method))] = posed.fallback_vertices[method_index(method)];
    doc["fallbacks"] = fallbacks;
    doc["dropped_gradient"] = {{"vertices", totals.sum.capped_vertices},
                               {"max", totals.sum.dropped_gradient_max},
                               {"sum", totals.sum.dropped_gradient_sum}};
    doc["influences_per_vertex"] = totals.sum.influence_count;
    std::cout << doc.dump(2) << "\n";
    return;
  }

  std::printf("scene       %s (%s)\n", loaded.label.c_str(), character.source.c_str());
  std::printf("animation   %s, time %.4f s\n", loaded.animation_label.c_str(), loaded.time);
  std::printf("vertices    %zu in %zu part(s); rest normals computed for %zu part(s)\n",
              stats.vertices, character.parts.size(), totals.computed_normal_parts);
  if (stats.flat_shaded_parts > 0)
    std::printf(
        "flat        %zu part(s) without NORMAL flat shaded (glTF 2.0): their %zu vertices are "
        "left out of the statistics (every method gives the face normal there)\n",
        stats.flat_shaded_parts, stats.flat_shaded_vertices);
  else if (std::any_of(character.parts.begin(), character.parts.end(),
                       [](const Part& part) { return flat_shaded(part, PrepareOptions{}); }))
    std::printf(
        "smoothed    parts without NORMAL are welded and smoothed (--smooth-missing-normals), "
        "not flat shaded as glTF 2.0 says\n");
  std::printf(
      "influences  %d slots per vertex (extended by zero-weight bones of the one-ring); "
      "%zu vertices capped, dropped |gradient| max %.4g, sum %.4g\n",
      totals.sum.influence_count, totals.sum.capped_vertices, totals.sum.dropped_gradient_max,
      totals.sum.dropped_gradient_sum);
  std::printf("fallbacks  ");
  for (NormalMethod method : kAllMethods)
    std::printf(" %s %zu", std::string(method_name(method)).c_str(),
                posed.fallback_vertices[method_index(method)]);
  std::printf("  (vertices with a degenerate normal, replaced by a defined one)\n");
  std::printf(
      "excluded    %zu vertices from vs recomputed (authored normal far from the face "
      "average: hard edges)\n",
      stats.excluded_from_recomputed);
  print_table("Angle to exact (eq. 1), degrees; share of vertices above 5/15/30 degrees",
              stats.vs_exact);
  print_table("Angle to recomputed (the posed mesh's face-averaged normals), degrees",
              stats.vs_recomputed);
}

}  // namespace

void add_stats_command(CLI::App& app) {
  auto options = std::make_shared<StatsOptions>();
  CLI::App* command = app.add_subcommand(
      "stats",
      "Angle error of each normal method (exact, eq2, eq3, blended, recomputed) against the\n"
      "exact normal and against the posed mesh's recomputed normals: mean, RMS, 95th\n"
      "percentile and max in degrees, and the share of vertices above 5, 15 and 30 degrees.");
  add_character_options(*command, options->character);
  command->add_flag("--json", options->json,
                    "print JSON with stable keys: methods.<method>.vs_exact|vs_recomputed."
                    "{mean_deg, rms_deg, p95_deg, max_deg, over5, over15, over30}, vertices, "
                    "scene, time, fallbacks.<method>, dropped_gradient.{vertices, max, sum}, "
                    "flat_shaded_parts, flat_shaded_vertices, smooth_missing_normals");
  command->callback([options] { run_stats(*options); });
}

}  // namespace skinray::cli
