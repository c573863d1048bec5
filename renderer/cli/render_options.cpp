#include "renderer/cli/render_options.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "renderer/figures/panel_size.h"
#include "renderer/study_options.h"
#include "skinning/base/input_error.h"

namespace skinray::cli {

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        // Options are stored as floats: 1e39 is a finite double but an infinite float.
        return end != text.c_str() && std::isfinite(value) &&
                       std::abs(value) <= double(std::numeric_limits<float>::max())
                   ? std::string()
                   : "must be a finite number within float range: " + text;
      },
      "");
}

void add_render_options(CLI::App& command, RenderSettings& settings, ProcessOptions& process,
                        std::string* facing) {
  // The command line's defaults: the panel follows the figure, the error scale the errors.
  settings.auto_size = true;
  settings.auto_error_max = true;
  command.add_option_function<std::string>(
      "--size",
      [&settings](const std::string& s) {
        parse_size(s, settings.width, settings.height);
        settings.auto_size = false;
      },
      "image size WxH in pixels (compare: of each panel); default: the shape of the figure as "
      "the camera sees it (from 9:16 to 16:9) at about " +
          std::to_string(kAutoPanelPixels) + " pixels, e.g. 480x640 for a standing figure");
  command.add_option("--spp", settings.spp, "samples per pixel (stratified, jittered)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  CLI::Option* azimuth =
      command
          .add_option("--azimuth", settings.framing.azimuth_deg,
                      facing ? "camera angle around +Y in degrees (0 looks along -Z), instead of "
                               "--facing"
                             : "camera angle around +Y in degrees (0 looks along -Z)")
          ->check(finite_number())
          ->check(CLI::Range(-1e6, 1e6));
  if (facing) {
    *facing = "auto";
    CLI::Option* side =
        command
            .add_option("--facing", *facing,
                        "where the still is seen from: auto (the character's front, glTF's +Z "
                        "turned by its root's yaw, unless the joint with the worst visible error "
                        "is hidden from it: then the one of 8 sides that shows it most), front, "
                        "back, left or right")
            ->type_name("auto|front|back|left|right")
            ->check(CLI::IsMember({"auto", "front", "back", "left", "right"}))
            ->capture_default_str();
    azimuth->excludes(side);
    azimuth->each([facing](const std::string&) { facing->clear(); });
  } else {
    azimuth->capture_default_str();
  }
  command
      .add_option("--elevation", settings.framing.elevation_deg,
                  "camera angle above the horizon in degrees")
      ->check(CLI::Range(-89.0f, 89.0f))
      ->check(finite_number())
      ->capture_default_str();
  command.add_option("--fov", settings.framing.vertical_fov_deg, "vertical field of view, degrees")
      ->check(CLI::Range(1.0f, 170.0f))
      ->check(finite_number())
      ->capture_default_str();
  // The light strengths, each 0 (off) or more.
  const struct {
    const char* name;
    float* value;
    const char* help;
  } lights[] = {{"--key", &settings.lights.key, "key light strength (near the camera; 0: off)"},
                {"--fill", &settings.lights.fill, "fill light strength (0: off)"},
                {"--rim", &settings.lights.rim, "rim light strength (behind; 0: off)"}};
  for (const auto& light : lights)
    command.add_option(light.name, *light.value, light.help)
        ->check(finite_number())
        ->check(CLI::Range(0.0, 1e6))
        ->capture_default_str();
  command.add_flag_callback(
      "--no-shadows", [&settings] { settings.shading.shadows = false; }, "no shadow rays");
  command.add_flag_callback(
      "--no-normal-maps", [&settings] { settings.shading.normal_maps = false; },
      "shade without the materials' normal maps");
  command
      .add_option_function<std::string>(
          "--normal-map-transform",
          [&settings](const std::string& s) {
            settings.shading.normal_map_transform = parse_normal_map_transform(s);
          },
          "how exact poses a normal map's texels: exact (default: cof(J) m', the true transform "
          "of a surface normal) or tbn (in exact's posed tangent frame, as engines do); the "
          "other methods always use their own tangent frame")
      ->check(CLI::IsMember({"exact", "tbn"}));
  command.add_flag(
      "--mapped", settings.mapped_errors,
      "error views: the angle between the normal-mapped shading normals, not the skinned ones");
  // The Phong coefficients (skinning/README.md, "Shading"), each in [0, max].
  const struct {
    const char* name;
    float* value;
    const char* help;
    float max;
  } phong[] = {{"--ambient", &settings.shading.ambient, "Phong ambient coefficient ka", 10.0f},
               {"--diffuse", &settings.shading.diffuse, "Phong diffuse coefficient kd", 10.0f},
               {"--specular", &settings.shading.specular, "Phong specular strength ks", 10.0f},
               {"--shininess", &settings.shading.shininess, "Phong exponent s", 10000.0f}};
  for (const auto& coefficient : phong)
    command.add_option(coefficient.name, *coefficient.value, coefficient.help)
        ->check(CLI::Range(0.0f, coefficient.max))
        ->check(finite_number())
        ->capture_default_str();
  command
      .add_option_function<std::string>(
          "--material",
          [&settings](const std::string& s) {
            settings.shading.material = parse_material_model(s);
          },
          "uniform (default: one glossy Phong material, kd, ks and s as given, with each part's "
          "base colour: a rough material has no highlight to compare) or gltf (each glTF "
          "material's metallic and roughness, times its metallic-roughness texture: s from the "
          "roughness, the highlight tinted by a metal's colour; skinning/README.md, Shading)")
      ->check(CLI::IsMember({"uniform", "gltf"}));
  command
      .add_option_function<std::string>(
          "--tone",
          [&settings](const std::string& s) { settings.shading.tone = parse_tone_curve(s); },
          "display curve of the shaded panels: shoulder (default: the radiance as it is up to "
          "0.5, then a Reinhard shoulder that reaches white only 25% above the brightest the "
          "lights and materials can make any point, so that no highlight clips; one curve for "
          "every panel) or none (values over 1 clip to white; with EXR output, the radiance "
          "itself)")
      ->check(CLI::IsMember({"shoulder", "none"}));
  command
      .add_option("--exposure", settings.shading.exposure,
                  "scales the radiance before the display curve")
      ->check(finite_number())
      ->check(CLI::Range(1e-3, 1e3))
      ->capture_default_str();
  command
      .add_option_function<std::vector<float>>(
          "--background",
          [&settings](const std::vector<float>& c) {
            if (c.size() != 3) throw InputError("--background: expected R,G,B (linear, 0..1)");
            settings.shading.background = glm::vec3(c[0], c[1], c[2]);
          },
          "background colour R,G,B (linear, 0..1; up to 1000 for HDR output)")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 1e3))
      ->delimiter(',')
      ->expected(3);
  command.add_option_function<std::string>(
      "--error-max", [&settings](const std::string& s) { parse_error_max(s, settings); },
      "error views: degrees at the top of the colour map (0.1..180), or auto (default): the "
      "99th percentile of the error panels' pixel errors rounded up to 1, 2 or 5 times a power "
      "of ten, at least 1 (turntable: one scale for all frames, from 8 frames of the whole "
      "turntable)");
  add_process_options(command, process);
}

void add_process_options(CLI::App& command, ProcessOptions& process) {
  command.add_option("--threads", process.threads, "worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  command
      .add_option("--max-memory-mb", process.max_memory_mb,
                  "refuse, before any work, images whose pixels need more memory than this "
                  "(MB; default: half of the physical memory); turntable frames waiting to be "
                  "written keep within it too")
      ->check(CLI::Range(1, 1 << 30));
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               threads);
}

}  // namespace skinray::cli
