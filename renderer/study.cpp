#include "renderer/study.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <tbb/info.h>
#include <unistd.h>

#include "renderer/figures/panel_size.h"
#include "renderer/images/image_library.h"
#include "renderer/parallel.h"
#include "renderer/study_options.h"
#include "skinning/base/input_error.h"
#include "skinning/base/timer.h"

namespace skinray {

std::size_t output_image_bytes(std::size_t pixels, int panels) {
  // Per pixel of each panel: the float panel (12 bytes), its copy in the layout (12), the 8-bit
  // sRGB copy (3) and the encoded file (at most about 4).
  constexpr std::size_t kBytesPerPixel = 12 + 12 + 3 + 4;
  return pixels * std::size_t(panels) * kBytesPerPixel;
}

std::size_t memory_limit_bytes(std::size_t max_memory_bytes) {
  if (max_memory_bytes > 0) return max_memory_bytes;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page_size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page_size > 0 ? std::size_t(pages) * std::size_t(page_size) / 2
                                    : std::size_t{4096} << 20;
}

std::size_t check_output_memory(const RenderSettings& settings, int panels, int error_panels,
                                std::size_t max_memory_bytes) {
  const std::size_t limit_mb = memory_limit_bytes(max_memory_bytes) >> 20;
  const std::size_t pixels =
      settings.auto_size ? max_auto_panel_pixels() : std::size_t(settings.width) * settings.height;
  // Every thread TBB may start (--threads can only lower it), whatever holds it back now.
  const int threads = tbb::info::default_concurrency();
  const std::size_t need = output_image_bytes(pixels, panels) +
                           render_working_bytes(settings, pixels, threads, error_panels);
  const std::size_t need_mb = (need + (std::size_t{1} << 20) - 1) >> 20;
  if (need_mb > limit_mb) {
    const std::string size =
        settings.auto_size
            ? "the automatic panel size (about " + std::to_string(kAutoPanelPixels) + " pixels)"
            : "--size " + std::to_string(settings.width) + "x" + std::to_string(settings.height);
    throw InputError(size + " with " + std::to_string(panels) + " panel image(s) needs about " +
                     std::to_string(need_mb) + " MB, more than --max-memory-mb " +
                     std::to_string(limit_mb) +
                     (max_memory_bytes ? "" : " (half of the physical memory)") +
                     ": use a smaller --size or raise --max-memory-mb");
  }
  return (limit_mb - need_mb) << 20;
}

std::string skinning_title_note(SkinningModel skinning) {
  if (skinning == SkinningModel::kLinearBlend) return "";
  return "   " + std::string(skinning_description(skinning));
}

Study::Study(const StudyRequest& request) : reference_(request.reference) {
  const Timer timer;
  const std::optional<Facing> facing =
      request.facing.empty() ? std::nullopt
                             : std::optional(parse_facing(request.facing, "--facing"));
  if (request.panels > 0)
    spare_memory_bytes_ = check_output_memory(request.settings, request.panels,
                                              request.error_panels, request.max_memory_bytes);
  preload_image_library();  // OpenImageIO loads while the character loads, poses and traces
  CharacterRequest character = request.character;
  character.metallic_roughness_textures = request.settings.shading.material == MaterialModel::kGltf;
  loaded_ = load_character(character);
  if (request.on_loaded) request.on_loaded(loaded_);
  times_.load = timer.seconds();
  prepared_ = prepare_for_reference(loaded_, reference_);
  prepared_.check_has_triangles();
  resolve_worst_time(loaded_, prepared_, tbb_ranges());
  focus_ = focus_request(request.focus, prepared_, "--focus");
  if (!request.still) {
    device_ = std::make_unique<EmbreeDevice>();
    return;
  }
  Bounds bounds;
  for (SkinningModel skinning : request.character.skinnings) {
    StudyPose& pose = poses_.emplace_back();
    pose.skinning = skinning;
    const std::span<const NormalMethod> model_methods = skinning_methods(skinning);
    std::vector<NormalMethod> methods = request.methods.empty()
                                            ? methods_with_reference(model_methods, reference_)
                                            : request.methods;
    // The facing's survey measures the first approximation against exact on the first pose.
    if (facing == Facing::kAuto && poses_.size() == 1)
      for (NormalMethod m : {NormalMethod::kExact, first_approximation(skinning)})
        if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
    pose.posed = pose_for_shading(prepared_, loaded_.animation, loaded_.time, methods, skinning,
                                  request.settings.shading);
    if (request.stats) pose.stats = character_error_stats(prepared_, pose.posed, model_methods);
    bounds.extend(pose.posed.bounds);
  }
  times_.pose = timer.seconds() - times_.load;
  // Before the bounds size anything: every pose has the same origin (the same bones).
  check_traceable(bounds, loaded_.character.source, "the posed character");
  device_ = std::make_unique<EmbreeDevice>();
  for (StudyPose& pose : poses_)
    pose.scene = std::make_unique<RayScene>(*device_, prepared_, pose.posed);
  times_.scene = timer.seconds() - times_.load - times_.pose;
  // The azimuth before the size: the figure's shape depends on where it is seen from.
  RenderSettings settings = request.settings;
  if (facing) {
    const StudyPose& first = poses_.front();
    facing_ = choose_facing(*facing, loaded_, *first.scene, first.posed, bounds, settings,
                            first.skinning);
    settings.framing.azimuth_deg = facing_->azimuth_deg;
  }
  settings_ = sized_settings(settings, bounds);
  view_ = make_frame_view(bounds, settings_);
}

const StudyPose& Study::pose() const {
  if (poses_.empty()) throw std::logic_error("Study::pose: a study made without a still");
  return poses_.front();
}

std::string Study::missing_normals_note() const {
  const std::size_t flat = prepared_.flat_shaded_parts();
  if (flat > 0)
    return "   " + std::to_string(flat) + (flat == 1 ? " part" : " parts") +
           " flat-shaded (no NORMAL, glTF 2.0)";
  const bool any_missing = std::any_of(
      loaded_.character.parts.begin(), loaded_.character.parts.end(),
      [](const Part& part) { return part.source_mesh >= 0 && part.mesh.normals.empty(); });
  return any_missing && loaded_.prepare_options.smooth_missing_normals
             ? "   missing normals smoothed (--smooth-missing-normals)"
             : "";
}

std::string Study::title() const {
  // Several models: each row's heading names its own, and each is measured against its exact.
  const std::string notes =
      poses_.size() > 1 ? "   one row per skinning"
                        : skinning_title_note(loaded_.skinning) + reference_note(reference_);
  char title[512];
  std::snprintf(title, sizeof title, "%s   animation %s   t = %.3f s%s%s%s", loaded_.label.c_str(),
                loaded_.animation_label.c_str(), loaded_.time,
                time_rule_note(loaded_.time_rule, loaded_.skinning).c_str(),
                missing_normals_note().c_str(), notes.c_str());
  return title;
}

}  // namespace skinray
