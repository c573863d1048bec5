// skinray render: one method's Phong image, or its error view against a reference (exact,
// recomputed or the posed limit surface).
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/render_options.h"
#include "renderer/figures/compare_layout.h"
#include "renderer/figures/compare_still.h"
#include "renderer/images/image_library.h"
#include "renderer/images/image_output.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "skinning/animation.h"
#include "skinning/base/timer.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

struct RenderCommand {
  CharacterOptions character;
  ReferenceOptions reference;
  RenderSettings settings;
  std::string method = "exact";
  std::string view = "shaded";
  std::string output;
  bool bare = false;  // error view without caption and colour bar
};

void run_render(const RenderCommand& options) {
  const Timer timer;
  preload_image_library();  // OpenImageIO loads while the character loads and renders
  const SkinningModel skinning = options.character.skinning;
  const NormalMethod method = method_option(options.method, "--method", skinning);
  const Reference reference = parse_reference(options.reference);
  check_mapped_errors(options.settings, reference.method);
  const bool error_view = options.view == "error";
  check_image_path(options.output);  // fail before the work, not after
  check_output_memory(options.settings, 1, error_view ? 1 : 0);
  const auto threads = limit_threads(options.settings.threads);

  const LoadedCharacter loaded = load_character(options.character);
  const double load_seconds = timer.seconds();
  const PreparedCharacter prepared = prepare_for_reference(loaded, reference);
  const NormalMethod one[] = {method};
  const std::vector<NormalMethod> methods =
      error_view ? methods_with_reference(one, reference) : std::vector<NormalMethod>{method};
  const PosedCharacter posed = pose_for_shading(prepared, loaded.animation, loaded.time, methods,
                                                skinning, options.settings.shading);
  const double pose_seconds = timer.seconds() - load_seconds;

  const RenderSettings settings = with_panel_size(options.settings, posed.bounds);
  check_output_memory(settings, 1, error_view ? 1 : 0);
  EmbreeDevice device;
  const RayScene scene(device, prepared, posed);
  const double scene_seconds = timer.seconds() - load_seconds - pose_seconds;
  const FrameView view = make_frame_view(posed, settings);
  const PanelSpec spec{error_view ? PanelSpec::Kind::kError : PanelSpec::Kind::kShaded, method,
                       reference.method};
  const std::string against(method_name(reference.method));
  RenderedPanels rendered = render_panels(scene, posed, view, settings, std::span(&spec, 1));
  const double before_layout = timer.seconds();
  PanelImage panel = std::move(rendered.panels[0]);
  Image image;
  if (error_view) {
    if (options.bare) {
      image = std::move(panel.image);
    } else {  // the map is only readable with its scale: caption and labelled colour bar
      char caption[160];
      std::snprintf(caption, sizeof caption, "error of %s%s\nmax %.1f deg, mean %.2f deg",
                    std::string(method_name(method)).c_str(),
                    versus_reference(reference.method).c_str(), panel.max_deg, panel.mean_deg);
      const LayoutPanel layout_panel{&panel.image, caption};
      char title[256];
      std::snprintf(title, sizeof title, "%s   animation %s   t = %.3f s%s%s%s",
                    loaded.label.c_str(), loaded.animation_label.c_str(), loaded.time,
                    missing_normals_note(loaded, prepared).c_str(),
                    skinning_title_note(skinning).c_str(), reference_note(reference).c_str());
      ColorBarSpec bar{.max_value = float(rendered.error_max_deg),
                       .label = error_bar_label(reference.method)};
      if (settings.auto_error_max) bar.label += ", automatic scale";
      image = compose_layout(std::span(&layout_panel, 1), title, bar).image;
    }
    std::printf("%s vs %s: max %.2f deg, mean %.3f deg over the image; colour scale 0 to %g deg\n",
                std::string(method_name(method)).c_str(), against.c_str(), panel.max_deg,
                panel.mean_deg, rendered.error_max_deg);
  } else {
    image = std::move(panel.image);
  }
  const double before_write = timer.seconds();
  write_image(image, options.output);
  const double write_seconds = timer.seconds() - before_write;
  std::printf("wrote %s (%dx%d, %d spp, %s, %s at %.3f s, %s)\n", options.output.c_str(),
              image.width, image.height, settings.spp,
              error_view ? ("error of " + options.method).c_str() : options.method.c_str(),
              loaded.label.c_str(), loaded.time, std::string(skinning_name(skinning)).c_str());
  std::fprintf(stderr,
               "time: load %.3f s, pose %.3f s, scene %.3f s, trace %.3f s, shade %.3f s, "
               "layout %.3f s, write %.3f s, total %.3f s\n",
               load_seconds, pose_seconds, scene_seconds, rendered.trace_seconds,
               rendered.shade_seconds, before_write - before_layout, write_seconds,
               timer.seconds());
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto options = std::make_shared<RenderCommand>();
  CLI::App* command = app.add_subcommand(
      "render", "Ray-trace one normal method (Phong, shadows) or its error view to an image");
  add_character_options(*command, options->character);
  add_reference_options(*command, options->reference);
  command
      ->add_option("--method", options->method,
                   "exact, eq2, eq3, blended or recomputed; with --skinning dqs: exact, rotation "
                   "or recomputed")
      ->capture_default_str();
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
  add_render_options(*command, options->settings);
  command->callback([options] { run_render(*options); });
}

}  // namespace skinray::cli
