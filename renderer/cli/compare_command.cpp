// skinray compare: the comparison still (exact, eq2, eq3, their error maps, and their close-ups of
// one joint) and its statistics.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/compare_figure_options.h"
#include "renderer/cli/method_help.h"
#include "renderer/cli/render_options.h"
#include "renderer/figures/compare_still.h"
#include "renderer/images/image_output.h"
#include "renderer/study.h"
#include "renderer/study_json.h"
#include "renderer/study_options.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"
#include "skinning/base/timer.h"

namespace skinray::cli {

namespace {

struct CompareCommand {
  CharacterRequest character;
  ReferenceOptions reference;
  RenderSettings settings;
  ProcessOptions process;
  CompareFigureOptions figure;  // --methods, --focus, --diff
  std::string facing;           // StudyRequest::facing (add_render_options)
  std::string output = "compare.png";
  bool quiet = false;
};

// The still's JSON beside it: same name, .json. Both paths are checked before any work.
std::filesystem::path checked_json_path(const std::filesystem::path& image_path) {
  std::filesystem::path json_path = image_path;
  json_path.replace_extension(".json");
  check_image_path(image_path);
  { const AtomicOutput probe(json_path); }
  return json_path;
}

// compare --skinning lbs,dqs: one row per model (its exact, its engine method, that method's
// error), from one camera framed on every model's pose, with each model's statistics.
void run_compare_skinnings(const CompareCommand& options) {
  const Timer timer;
  if (!options.figure.methods.empty())
    throw InputError(
        "--methods: with several --skinning models each row shows the model's exact and its "
        "engine method (" +
        engine_methods_text() + "); compare one model for other methods");
  if (options.figure.diff)
    throw InputError("--diff: with several --skinning models there is no --diff");
  if (options.figure.focus != "auto" && options.figure.focus != "none")
    throw InputError("--focus " + options.figure.focus +
                     ": with several --skinning models there is no close-up row");
  const std::filesystem::path image_path = options.output;
  const std::filesystem::path json_path = checked_json_path(image_path);
  const auto threads = limit_threads(options.process.threads);
  const int rows = int(options.character.skinnings.size());
  const Study study({.character = options.character,
                     .settings = options.settings,
                     .panels = skinning_compare_panel_count(rows),
                     .error_panels = rows,
                     .max_memory_bytes = options.process.max_memory_bytes(),
                     .stats = true,
                     .facing = options.facing,
                     .on_loaded = load_warning_printer(options.quiet)});
  std::vector<SkinningRowInput> inputs;
  std::vector<SkinningStats> per_model;
  for (const StudyPose& pose : study.poses()) {
    inputs.push_back({pose.skinning, pose.scene.get(), &pose.posed});
    per_model.push_back({pose.skinning, &pose.posed, &*pose.stats});
  }
  const LoadedCharacter& loaded = study.loaded();
  const SkinningCompareStill still =
      render_skinning_compare_still(inputs, study.view(), study.title(), study.settings());
  check_not_blank(still.hit_samples, loaded.character.source);
  const std::string json_text =
      compare_skinnings_document(loaded, per_model, still, study.settings(), image_path.string(),
                                 study.facing())
          .dump(2) +
      "\n";
  const double before_write = timer.seconds();
  write_image_and_text(still.layout.image, image_path, json_text, json_path);
  const double write_seconds = timer.seconds() - before_write;
  std::printf("wrote %s (%dx%d, one row per skinning) and %s\n", image_path.string().c_str(),
              still.layout.image.width, still.layout.image.height, json_path.string().c_str());
  for (std::size_t r = 0; r < study.poses().size(); ++r) {
    const StudyPose& pose = study.poses()[r];
    const ErrorPanelStats& e = still.errors[r];
    const AngleErrorStats& v = pose.stats->vs_exact[method_index(e.method)];
    const std::string model(skinning_name(pose.skinning));
    std::printf(
        "  %s %-10s vs %s exact: vertices max %6.2f mean %6.3f deg | pixels max %6.2f mean "
        "%6.3f deg\n",
        model.c_str(), std::string(method_name(e.method)).c_str(), model.c_str(), v.max_deg,
        v.mean_deg, e.max_deg, e.mean_deg);
  }
  std::fprintf(stderr,
               "time: load %.3f s, pose+stats %.3f s, trace %.3f s, shade %.3f s, layout %.3f s, "
               "write %.3f s, total %.3f s\n",
               study.times().load, study.times().pose, still.trace_seconds, still.shade_seconds,
               still.layout_seconds, write_seconds, timer.seconds());
}

void run_compare(const CompareCommand& options) {
  const Reference reference = parse_reference(options.reference);
  check_mapped_errors(options.settings, reference.method);
  if (options.character.skinnings.size() > 1) {
    if (reference.needs_limit() || reference.method != NormalMethod::kExact)
      throw InputError(
          "--reference and --rest-normals take one --skinning model (each row is measured "
          "against its own exact normal)");
    return run_compare_skinnings(options);
  }
  const Timer timer;
  const SkinningModel skinning = options.character.skinning();
  const std::vector<NormalMethod> compared = compared_methods(options.figure.methods, skinning);
  const std::filesystem::path image_path = options.output;
  const std::filesystem::path json_path = checked_json_path(image_path);
  const bool close_ups = options.figure.focus != "none";
  const auto threads = limit_threads(options.process.threads);
  const Study study(
      {.character = options.character,
       .reference = reference,
       .settings = options.settings,
       .panels = compare_panel_count(compared, options.figure.diff, close_ups, reference.method),
       .error_panels = compare_error_panel_count(compared, reference.method),
       .max_memory_bytes = options.process.max_memory_bytes(),
       .stats = true,
       .focus = options.figure.focus,
       .facing = options.facing,
       .on_loaded = load_warning_printer(options.quiet)});
  const FocusRequest& focus = study.focus();
  const StudyPose& pose = study.pose();
  const CharacterErrorStats& stats = *pose.stats;
  const CompareStill still = render_compare_still(*pose.scene, pose.posed, study.view(), compared,
                                                  study.title(), study.settings(),
                                                  {.diff = options.figure.diff,
                                                   .focus = focus,
                                                   .skinning = skinning,
                                                   .reference = reference.method});
  check_not_blank(still.hit_samples, study.loaded().character.source);
  const std::string json_text =
      compare_document(study.loaded(), pose.posed, stats, still, study.settings(),
                       image_path.string(), study.facing())
          .dump(2) +
      "\n";
  const double before_write = timer.seconds();
  write_image_and_text(still.layout.image, image_path, json_text, json_path);
  const double write_seconds = timer.seconds() - before_write;

  const double total = timer.seconds();
  std::printf("wrote %s (%dx%d) and %s\n", image_path.string().c_str(), still.layout.image.width,
              still.layout.image.height, json_path.string().c_str());
  for (const ErrorPanelStats& e : still.errors) {
    const AngleErrorStats& v = stats.against(e.reference)[method_index(e.method)];
    std::printf(
        "  %-10s vs %s: vertices max %6.2f mean %6.3f deg | pixels max %6.2f mean "
        "%6.3f deg\n",
        std::string(method_name(e.method)).c_str(), std::string(method_name(e.reference)).c_str(),
        v.max_deg, v.mean_deg, e.max_deg, e.mean_deg);
  }
  if (stats.has_limit && stats.limit.excluded() > 0)
    std::printf("  limit surface: %zu vertices left out (creases, non-manifold, degenerate)\n",
                stats.limit.excluded());
  if (study.facing())
    std::printf("  seen from: %s, azimuth %.1f deg (%s)\n", study.facing()->side.c_str(),
                study.facing()->azimuth_deg, study.facing()->why.c_str());
  if (!still.no_focus_reason.empty()) std::printf("  %s\n", still.no_focus_reason.c_str());
  if (still.focus)
    std::printf("  close-up: %s, %zu visible vertices%s\n", still.focus->joint.c_str(),
                still.focus->visible_vertices,
                still.focus->visible_vertices ? "" : " (not seen in the full view)");
  std::fprintf(stderr,
               "time: load %.3f s, pose+stats %.3f s, trace %.3f s, shade %.3f s, focus %.3f s, "
               "layout %.3f s, write %.3f s, total %.3f s\n",
               study.times().load, study.times().pose, still.trace_seconds, still.shade_seconds,
               still.focus_seconds, still.layout_seconds, write_seconds, total);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto options = std::make_shared<CompareCommand>();
  CLI::App* command = app.add_subcommand("compare", compare_command_help());
  add_character_options(*command, options->character, /*with_time=*/true,
                        /*several_skinnings=*/true);
  add_quiet_flag(*command, options->quiet);
  add_reference_options(*command, options->reference);
  add_compare_figure_options(*command, options->figure);
  command->add_option("-o,--output", options->output, "image file (.png, .exr, .tif, .jpg)")
      ->capture_default_str();
  add_render_options(*command, options->settings, options->process, &options->facing);
  command->callback([options] { run_compare(*options); });
}

}  // namespace skinray::cli
