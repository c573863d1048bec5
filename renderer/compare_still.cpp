#include "renderer/compare_still.h"

#include <chrono>
#include <cstdio>

namespace skinray {

std::vector<NormalMethod> default_compared_methods() {
  return {NormalMethod::kEq2, NormalMethod::kEq3};
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string shaded_caption(char letter, NormalMethod method) {
  return std::string("(") + letter + ") " + std::string(method_name(method)) + "\n" +
         std::string(method_description(method));
}

std::string error_caption(char letter, NormalMethod method, const ErrorView& error) {
  char stats[96];
  std::snprintf(stats, sizeof stats, "max %.1f deg, mean %.2f deg", error.max_deg, error.mean_deg);
  return std::string("(") + letter + ") error of " + std::string(method_name(method)) + "\n" +
         stats;
}

}  // namespace

CompareStill render_compare_still(const RayScene& scene, const PosedCharacter& posed,
                                  const FrameView& view, std::span<const NormalMethod> compared,
                                  const std::string& title, const RenderSettings& settings) {
  std::vector<NormalMethod> methods;
  for (NormalMethod m : compared)
    if (m != NormalMethod::kExact) methods.push_back(m);

  CompareStill still;
  auto start = std::chrono::steady_clock::now();
  const FrameHits hits = trace_frame(scene, view, settings);
  still.trace_seconds = seconds_since(start);

  start = std::chrono::steady_clock::now();
  std::vector<Image> shaded;
  shaded.push_back(shade_method(hits, scene, posed, view, NormalMethod::kExact, settings));
  for (NormalMethod m : methods)
    shaded.push_back(shade_method(hits, scene, posed, view, m, settings));
  std::vector<ErrorView> errors;
  for (NormalMethod m : methods) errors.push_back(shade_error(hits, scene, posed, m, settings));
  still.shade_seconds = seconds_since(start);

  start = std::chrono::steady_clock::now();
  std::vector<LayoutPanel> panels;
  char letter = 'a';
  panels.push_back({&shaded[0], shaded_caption(letter++, NormalMethod::kExact)});
  for (std::size_t i = 0; i < methods.size(); ++i)
    panels.push_back({&shaded[i + 1], shaded_caption(letter++, methods[i])});
  for (std::size_t i = 0; i < methods.size(); ++i) {
    panels.push_back({&errors[i].image, error_caption(letter++, methods[i], errors[i])});
    still.errors.push_back({methods[i], errors[i].max_deg, errors[i].mean_deg});
  }
  std::optional<ColorBarSpec> bar;
  if (!methods.empty()) {
    bar = ColorBarSpec{};
    bar->max_value = settings.error_max_deg;
  }
  still.layout = compose_layout(panels, title, bar);
  still.layout_seconds = seconds_since(start);
  return still;
}

}  // namespace skinray
