// skinray render: one method's Phong image, or its error view against a reference (exact,
// recomputed or the posed limit surface).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/render_options.h"
#include "renderer/figures/compare_layout.h"
#include "renderer/figures/compare_still.h"
#include "renderer/images/image_output.h"
#include "renderer/study.h"
#include "renderer/study_options.h"
#include "skinning/base/timer.h"

namespace skinray::cli {

namespace {

struct RenderCommand {
  CharacterRequest character;
  ReferenceOptions reference;
  RenderSettings settings;
  ProcessOptions process;
  std::string method = "exact";
  std::string view = "shaded";
  std::string output;
  std::string facing;  // StudyRequest::facing (add_render_options)
  bool bare = false;   // error view without caption and colour bar
  bool quiet = false;
};

void run_render(const RenderCommand& options) {
  const Timer timer;
  const SkinningModel skinning = options.character.skinning();
  const NormalMethod method = method_for_skinning(options.method, "--method", skinning);
  const Reference reference = parse_reference(options.reference);
  check_mapped_errors(options.settings, reference.method);
  const bool error_view = options.view == "error";
  check_image_path(options.output);  // fail before the work, not after
  const auto threads = limit_threads(options.process.threads);

  const NormalMethod one[] = {method};
  const Study study({.character = options.character,
                     .reference = reference,
                     .methods = error_view ? methods_with_reference(one, reference)
                                           : std::vector<NormalMethod>{method},
                     .settings = options.settings,
                     .panels = 1,
                     .error_panels = error_view ? 1 : 0,
                     .max_memory_bytes = options.process.max_memory_bytes(),
                     .facing = options.facing,
                     .on_loaded = load_warning_printer(options.quiet)});
  const RenderSettings& settings = study.settings();
  const PanelSpec spec{error_view ? PanelSpec::Kind::kError : PanelSpec::Kind::kShaded, method,
                       reference.method};
  RenderedPanels rendered = render_panels(*study.pose().scene, study.pose().posed, study.view(),
                                          settings, std::span(&spec, 1));
  check_not_blank(rendered.hit_samples, study.loaded().character.source);
  const double before_layout = timer.seconds();
  PanelImage panel = std::move(rendered.panels[0]);
  Image image;
  if (error_view && !options.bare) {  // the map is only readable with its scale
    image = error_view_layout(panel, method, reference.method, study.title(),
                              rendered.error_max_deg, settings.auto_error_max)
                .image;
  } else {
    image = std::move(panel.image);
  }
  if (error_view)
    std::printf("%s vs %s: max %.2f deg, mean %.3f deg over the image; colour scale 0 to %g deg\n",
                std::string(method_name(method)).c_str(),
                std::string(method_name(reference.method)).c_str(), panel.max_deg, panel.mean_deg,
                rendered.error_max_deg);
  const double before_write = timer.seconds();
  write_image(image, options.output);
  const double write_seconds = timer.seconds() - before_write;
  const LoadedCharacter& loaded = study.loaded();
  std::printf("wrote %s (%dx%d, %d spp, %s, %s at %.3f s, %s)\n", options.output.c_str(),
              image.width, image.height, settings.spp,
              error_view ? ("error of " + options.method).c_str() : options.method.c_str(),
              loaded.label.c_str(), loaded.time, std::string(skinning_name(skinning)).c_str());
  const StudyTimes& times = study.times();
  std::fprintf(stderr,
               "time: load %.3f s, pose %.3f s, scene %.3f s, trace %.3f s, shade %.3f s, "
               "layout %.3f s, write %.3f s, total %.3f s\n",
               times.load, times.pose, times.scene, rendered.trace_seconds, rendered.shade_seconds,
               before_write - before_layout, write_seconds, timer.seconds());
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto options = std::make_shared<RenderCommand>();
  CLI::App* command = app.add_subcommand(
      "render", "Ray-trace one normal method (Phong, shadows) or its error view to an image");
  add_character_options(*command, options->character);
  add_quiet_flag(*command, options->quiet);
  add_reference_options(*command, options->reference);
  command->add_option("--method", options->method, method_choices_text())->capture_default_str();
  command
      ->add_option(
          "--view", options->view,
          "shaded: Phong image; error: angle to the reference normal (--reference, default "
          "exact), colour-mapped, with a labelled colour bar")
      ->check(CLI::IsMember({"shaded", "error"}))
      ->capture_default_str();
  command->add_flag("--bare", options->bare,
                    "error view: the colour-mapped image alone, without the caption and the "
                    "labelled colour bar that are otherwise added below it");
  command->add_option("-o,--output", options->output, "image file (.png, .exr, .tif, .jpg)")
      ->required();
  add_render_options(*command, options->settings, options->process, &options->facing);
  command->callback([options] { run_render(*options); });
}

}  // namespace skinray::cli
