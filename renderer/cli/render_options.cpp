#include "renderer/cli/render_options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include <unistd.h>

#include <tbb/info.h>

#include "renderer/cli/character_options.h"
#include "renderer/figures/compare_still.h"
#include "renderer/figures/panel_size.h"
#include "renderer/tracing/frame_renderer.h"
#include "skinning/base/input_error.h"

namespace skinray::cli {

void parse_size(const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X') ||
      w < 1 || h < 1 || w > 16384 || h > 16384)
    throw InputError("--size " + text + ": expected WIDTHxHEIGHT, e.g. 640x480 (1..16384)");
  width = w, height = h;
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        return end != text.c_str() && std::isfinite(value) ? std::string()
                                                           : "must be a finite number: " + text;
      },
      "");
}

NormalMapTransform parse_normal_map_transform(const std::string& text) {
  if (text == "exact") return NormalMapTransform::kExact;
  if (text == "tbn") return NormalMapTransform::kTbn;
  throw InputError("'" + text + "' is not exact or tbn");
}

void parse_error_max(const std::string& text, RenderSettings& settings) {
  if (text == "auto") {
    settings.auto_error_max = true;
    return;
  }
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(value) || value < 0.1 || value > 180.0)
    throw InputError("--error-max " + text + ": expected auto or degrees from 0.1 to 180");
  settings.error_max_deg = float(value);
  settings.auto_error_max = false;
}

void add_render_options(CLI::App& command, RenderSettings& settings) {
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
  command
      .add_option("--azimuth", settings.framing.azimuth_deg,
                  "camera angle around +Y in degrees (0 looks along -Z)")
      ->check(finite_number())
      ->capture_default_str();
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
  command.add_option("--key", settings.lights.key, "key light strength (near the camera; 0: off)")
      ->check(CLI::NonNegativeNumber)
      ->check(finite_number())
      ->capture_default_str();
  command.add_option("--fill", settings.lights.fill, "fill light strength (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->check(finite_number())
      ->capture_default_str();
  command.add_option("--rim", settings.lights.rim, "rim light strength (behind; 0: off)")
      ->check(CLI::NonNegativeNumber)
      ->check(finite_number())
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
  command.add_option("--ambient", settings.shading.ambient, "Phong ambient coefficient ka")
      ->check(CLI::Range(0.0f, 10.0f))
      ->check(finite_number())
      ->capture_default_str();
  command.add_option("--diffuse", settings.shading.diffuse, "Phong diffuse coefficient kd")
      ->check(CLI::Range(0.0f, 10.0f))
      ->check(finite_number())
      ->capture_default_str();
  command.add_option("--specular", settings.shading.specular, "Phong specular strength ks")
      ->check(CLI::Range(0.0f, 10.0f))
      ->check(finite_number())
      ->capture_default_str();
  command.add_option("--shininess", settings.shading.shininess, "Phong exponent s")
      ->check(CLI::Range(0.0f, 10000.0f))
      ->check(finite_number())
      ->capture_default_str();
  command
      .add_option_function<std::vector<float>>(
          "--background",
          [&settings](const std::vector<float>& c) {
            if (c.size() != 3) throw InputError("--background: expected R,G,B (linear, 0..1)");
            settings.shading.background = glm::vec3(c[0], c[1], c[2]);
          },
          "background colour R,G,B (linear, 0..1)")
      ->check(finite_number())
      ->delimiter(',')
      ->expected(3);
  command.add_option_function<std::string>(
      "--error-max", [&settings](const std::string& s) { parse_error_max(s, settings); },
      "error views: degrees at the top of the colour map (0.1..180), or auto (default): the "
      "99th percentile of the error panels' pixel errors rounded up to 1, 2 or 5 times a power "
      "of ten, at least 1 (turntable: one scale for all frames, from 8 frames of the whole "
      "turntable)");
  command.add_option("--threads", settings.threads, "worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  command
      .add_option("--max-memory-mb", settings.max_memory_mb,
                  "refuse, before any work, images whose pixels need more memory than this "
                  "(MB; default: half of the physical memory); turntable frames waiting to be "
                  "written keep within it too")
      ->check(CLI::Range(1, 1 << 30));
}

void check_mapped_errors(const RenderSettings& settings, NormalMethod reference) {
  if (settings.mapped_errors && reference == NormalMethod::kLimit)
    throw InputError(
        "--mapped: the limit reference has no tangent frame, so no normal-mapped normal to "
        "compare with (use --reference exact or recomputed)");
}

std::size_t output_image_bytes(int width, int height, int panels) {
  // Per pixel of each panel: the float panel (12 bytes), its copy in the layout (12), the 8-bit
  // sRGB copy (3) and the encoded file (at most about 4).
  constexpr std::size_t kBytesPerPixel = 12 + 12 + 3 + 4;
  return std::size_t(width) * std::size_t(height) * std::size_t(panels) * kBytesPerPixel;
}

std::size_t check_output_memory(const RenderSettings& settings, int panels, int error_panels) {
  std::size_t limit_mb = std::size_t(settings.max_memory_mb);
  if (limit_mb == 0) {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page_size = ::sysconf(_SC_PAGE_SIZE);
    limit_mb = pages > 0 && page_size > 0 ? std::size_t(pages) * std::size_t(page_size) / 2 >> 20
                                          : std::size_t{4096};
  }
  const int threads = settings.threads > 0 ? settings.threads : tbb::info::default_concurrency();
  const std::size_t need = output_image_bytes(settings.width, settings.height, panels) +
                           render_working_bytes(settings, threads, error_panels);
  const std::size_t need_mb = (need + (std::size_t{1} << 20) - 1) >> 20;
  if (need_mb > limit_mb)
    throw InputError("--size " + std::to_string(settings.width) + "x" +
                     std::to_string(settings.height) + " with " + std::to_string(panels) +
                     " panel image(s) needs about " + std::to_string(need_mb) +
                     " MB, more than --max-memory-mb " + std::to_string(limit_mb) +
                     (settings.max_memory_mb ? "" : " (half of the physical memory)") +
                     ": use a smaller --size or raise --max-memory-mb");
  return (limit_mb - need_mb) << 20;
}

RenderSettings with_panel_size(const RenderSettings& settings, const Bounds& bounds) {
  RenderSettings sized = settings;
  if (settings.auto_size) {
    const PanelSize size = auto_panel_size(bounds, settings.framing);
    sized.width = size.width, sized.height = size.height;
  }
  return sized;
}

std::vector<NormalMethod> compared_methods(const std::vector<std::string>& added,
                                           SkinningModel skinning) {
  std::vector<NormalMethod> methods = default_compared_methods(skinning);
  for (const std::string& name : added) {
    const NormalMethod method = method_option(name, "--methods", skinning);
    if (method != NormalMethod::kExact &&
        std::find(methods.begin(), methods.end(), method) == methods.end())
      methods.push_back(method);
  }
  return methods;
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               threads);
}

FocusRequest focus_request(const std::string& text, const PreparedCharacter& prepared,
                           const char* option) {
  if (text == "none") return {};
  if (text == "auto") return {FocusRequest::Kind::kAuto};
  try {
    return {FocusRequest::Kind::kJoint, find_focus_joint(prepared, text)};
  } catch (const InputError& e) {
    throw InputError(std::string(option) + ": " + e.what());
  }
}

}  // namespace skinray::cli
