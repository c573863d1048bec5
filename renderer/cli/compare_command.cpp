// skinray compare: the comparison still (exact, eq2, eq3, their error maps, and their close-ups of
// one joint) and its statistics.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/render_options.h"
#include "renderer/cli/stats_json.h"
#include "renderer/figures/compare_still.h"
#include "renderer/images/image_library.h"
#include "renderer/images/image_output.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/ray_scene.h"
#include "scenes/atomic_file.h"
#include "skinning/angle_error.h"
#include "skinning/base/input_error.h"
#include "skinning/base/timer.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

struct CompareCommand {
  CharacterOptions character;
  ReferenceOptions reference;
  RenderSettings settings;
  std::vector<std::string> methods;  // added to eq2 and eq3
  std::string focus = "auto";        // auto, none or a joint name
  std::string output = "compare.png";
  bool diff = false;  // --diff: the luminance difference panels
};

// The still and its statistics appear together or not at all: both are written whole to their
// temporary names first, then renamed, the JSON last; should that rename fail, the new still is
// taken away again.
void write_still_and_json(const Image& image, const std::filesystem::path& image_path,
                          const std::string& json_text, const std::filesystem::path& json_path) {
  AtomicOutput json_output(json_path);
  json_output.write(bytes_of(json_text));
  AtomicOutput image_output(image_path);
  image_output.write(encode_image(image, image_path));
  image_output.commit();
  try {
    json_output.commit();
  } catch (const InputError&) {
    std::error_code ec;
    std::filesystem::remove(image_path, ec);
    throw;
  }
}

// compare --skinning lbs,dqs: one row per model (its exact, its engine method, that method's
// error), from one camera framed on every model's pose, with each model's statistics.
void run_compare_skinnings(const CompareCommand& options) {
  preload_image_library();
  const Timer timer;
  if (!options.methods.empty())
    throw InputError(
        "--methods: with several --skinning models each row shows the model's exact and its "
        "engine method (lbs blended, dqs rotation); compare one model for other methods");
  if (options.diff) throw InputError("--diff: with several --skinning models there is no --diff");
  if (options.focus != "auto" && options.focus != "none")
    throw InputError("--focus " + options.focus +
                     ": with several --skinning models there is no close-up row");
  const std::vector<SkinningModel>& skinnings = options.character.skinnings;
  const std::filesystem::path image_path = options.output;
  std::filesystem::path json_path = image_path;
  json_path.replace_extension(".json");
  check_image_path(image_path);  // fail before the work, not after
  { const AtomicOutput probe(json_path); }
  const int rows = int(skinnings.size());
  check_output_memory(options.settings, skinning_compare_panel_count(rows), rows);
  const auto threads = limit_threads(options.settings.threads);

  const LoadedCharacter first = load_character(options.character);
  const double load_seconds = timer.seconds();
  const PreparedCharacter prepared = prepare_character(first.character, first.prepare_options);
  std::vector<PosedCharacter> posed;
  std::vector<CharacterErrorStats> stats;
  Bounds bounds;
  for (std::size_t r = 0; r < skinnings.size(); ++r) {
    posed.push_back(pose_for_shading(prepared, first.animation, first.time,
                                     skinning_methods(skinnings[r]), skinnings[r],
                                     options.settings.shading));
    stats.push_back(character_error_stats(prepared, posed.back(), skinning_methods(skinnings[r])));
    bounds.extend(posed.back().bounds);
  }
  const double pose_seconds = timer.seconds() - load_seconds;

  const RenderSettings settings = with_panel_size(options.settings, bounds);
  check_output_memory(settings, skinning_compare_panel_count(rows), rows);
  EmbreeDevice device;
  std::vector<std::unique_ptr<RayScene>> scenes;
  std::vector<SkinningRowInput> inputs;
  for (std::size_t r = 0; r < skinnings.size(); ++r) {
    scenes.push_back(std::make_unique<RayScene>(device, prepared, posed[r]));
    inputs.push_back({skinnings[r], scenes.back().get(), &posed[r]});
  }
  const FrameView view = make_frame_view(bounds, settings);
  char title[512];
  std::snprintf(title, sizeof title, "%s   animation %s   t = %.3f s%s   one row per skinning",
                first.label.c_str(), first.animation_label.c_str(), first.time,
                missing_normals_note(first, prepared).c_str());
  const SkinningCompareStill still = render_skinning_compare_still(inputs, view, title, settings);
  std::vector<SkinningStats> per_model;
  for (std::size_t r = 0; r < skinnings.size(); ++r)
    per_model.push_back({skinnings[r], &posed[r], &stats[r]});
  const nlohmann::ordered_json doc =
      compare_skinnings_document(first, per_model, still, settings, image_path.string());
  const std::string json_text = doc.dump(2) + "\n";
  const double before_write = timer.seconds();
  write_still_and_json(still.layout.image, image_path, json_text, json_path);
  const double write_seconds = timer.seconds() - before_write;
  std::printf("wrote %s (%dx%d, one row per skinning) and %s\n", image_path.string().c_str(),
              still.layout.image.width, still.layout.image.height, json_path.string().c_str());
  for (std::size_t r = 0; r < skinnings.size(); ++r) {
    const ErrorPanelStats& e = still.errors[r];
    const AngleErrorStats& v = stats[r].vs_exact[method_index(e.method)];
    std::printf(
        "  %s %-10s vs %s exact: vertices max %6.2f mean %6.3f deg | pixels max %6.2f mean "
        "%6.3f deg\n",
        std::string(skinning_name(skinnings[r])).c_str(),
        std::string(method_name(e.method)).c_str(),
        std::string(skinning_name(skinnings[r])).c_str(), v.max_deg, v.mean_deg, e.max_deg,
        e.mean_deg);
  }
  std::fprintf(stderr,
               "time: load %.3f s, pose+stats %.3f s, trace %.3f s, shade %.3f s, layout %.3f s, "
               "write %.3f s, total %.3f s\n",
               load_seconds, pose_seconds, still.trace_seconds, still.shade_seconds,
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
  preload_image_library();  // OpenImageIO loads while the character loads and renders
  const Timer timer;
  const SkinningModel skinning = options.character.skinning;
  const std::vector<NormalMethod> compared = compared_methods(options.methods, skinning);
  const std::filesystem::path image_path = options.output;
  std::filesystem::path json_path = image_path;
  json_path.replace_extension(".json");
  check_image_path(image_path);  // fail before the work, not after
  { const AtomicOutput probe(json_path); }
  const bool close_ups = options.focus != "none";
  // Error panels: the compared methods', and exact's against another reference.
  const int methods = compare_error_panel_count(compared, reference.method);
  const int panels = compare_panel_count(compared, options.diff, close_ups, reference.method);
  check_output_memory(options.settings, panels, methods);
  const auto threads = limit_threads(options.settings.threads);

  const LoadedCharacter loaded = load_character(options.character);
  const double load_seconds = timer.seconds();
  const PreparedCharacter prepared = prepare_for_reference(loaded, reference);
  const FocusRequest focus = focus_request(options.focus, prepared, "--focus");
  const std::span<const NormalMethod> all_methods = skinning_methods(skinning);
  const PosedCharacter posed = pose_for_shading(prepared, loaded.animation, loaded.time,
                                                methods_with_reference(all_methods, reference),
                                                skinning, options.settings.shading);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, all_methods);
  const double pose_seconds = timer.seconds() - load_seconds;

  const RenderSettings settings = with_panel_size(options.settings, posed.bounds);
  check_output_memory(settings, panels, methods);
  EmbreeDevice device;
  const RayScene scene(device, prepared, posed);
  const FrameView view = make_frame_view(posed, settings);
  char title[512];
  std::snprintf(title, sizeof title, "%s   animation %s   t = %.3f s%s%s%s", loaded.label.c_str(),
                loaded.animation_label.c_str(), loaded.time,
                missing_normals_note(loaded, prepared).c_str(),
                skinning_title_note(skinning).c_str(), reference_note(reference).c_str());
  const CompareStill still = render_compare_still(
      scene, posed, view, compared, title, settings,
      {.diff = options.diff, .focus = focus, .skinning = skinning, .reference = reference.method});
  const nlohmann::ordered_json doc =
      compare_document(loaded, posed, stats, still, settings, image_path.string());
  const std::string json_text = doc.dump(2) + "\n";
  const double before_write = timer.seconds();
  write_still_and_json(still.layout.image, image_path, json_text, json_path);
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
  if (still.focus)
    std::printf("  close-up: %s, %zu visible vertices%s\n", still.focus->joint.c_str(),
                still.focus->visible_vertices,
                still.focus->visible_vertices ? "" : " (not seen in the full view)");
  std::fprintf(stderr,
               "time: load %.3f s, pose+stats %.3f s, trace %.3f s, shade %.3f s, focus %.3f s, "
               "layout %.3f s, write %.3f s, total %.3f s\n",
               load_seconds, pose_seconds, still.trace_seconds, still.shade_seconds,
               still.focus_seconds, still.layout_seconds, write_seconds, total);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto options = std::make_shared<CompareCommand>();
  CLI::App* command = app.add_subcommand(
      "compare",
      "Comparison still: (a) exact, (b) eq2, (c) eq3, (d)(e) their angle error to exact, with\n"
      "the statistics as JSON beside the image (same name, .json); under them the same panels\n"
      "as close-ups of one joint (--focus). --skinning dqs: exact against rotation.\n"
      "--skinning lbs,dqs: one row per skinning (its exact, its engine method: lbs blended,\n"
      "dqs rotation, and that method's error), no close-ups");
  add_character_options(*command, options->character, /*with_time=*/true,
                        /*several_skinnings=*/true);
  add_reference_options(*command, options->reference);
  command
      ->add_option("--methods", options->methods,
                   "more methods to compare with exact after eq2 and eq3 (lbs) or rotation "
                   "(dqs), comma-separated: blended, recomputed (lbs); recomputed (dqs)")
      ->delimiter(',');
  command
      ->add_option("--focus", options->focus,
                   "close-ups under the full figures: auto (the joint whose vertices seen in the "
                   "full view have the largest p95 error of the first compared method), a joint "
                   "name, or none")
      ->capture_default_str();
  command->add_option("-o,--output", options->output, "image file (.png, .exr, .tif, .jpg)")
      ->capture_default_str();
  command->add_flag("--diff", options->diff,
                    "also, per compared method, its shaded image's luminance (Rec. 709) minus "
                    "exact's: blue darker, red brighter, on a symmetric scale of its own (the "
                    "99th percentile of |difference| rounded up to a 1-2-5 step)");
  add_render_options(*command, options->settings);
  command->callback([options] { run_compare(*options); });
}

}  // namespace skinray::cli
