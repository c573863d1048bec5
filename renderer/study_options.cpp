#include "renderer/study_options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string_view>

#include "skinning/base/input_error.h"
#include "skinning/base/parse_integer.h"

namespace skinray {

void parse_size(const std::string& text, int& width, int& height) {
  const std::size_t x = text.find_first_of("xX");
  const std::string_view all = text;
  const std::optional<int64_t> w =
      x == text.npos ? std::nullopt : parse_integer(all.substr(0, x), 1, 16384);
  const std::optional<int64_t> h =
      x == text.npos ? std::nullopt : parse_integer(all.substr(x + 1), 1, 16384);
  if (!w || !h)
    throw InputError("--size " + text + ": expected WIDTHxHEIGHT, e.g. 640x480 (1..16384)");
  width = int(*w), height = int(*h);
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

void check_mapped_errors(const RenderSettings& settings, NormalMethod reference) {
  if (settings.mapped_errors && reference == NormalMethod::kLimit)
    throw InputError(
        "--mapped: the limit reference has no tangent frame, so no normal-mapped normal to "
        "compare with (use --reference exact or recomputed)");
}

std::vector<NormalMethod> compared_methods(const std::vector<std::string>& added,
                                           SkinningModel skinning) {
  std::vector<NormalMethod> methods = default_compared_methods(skinning);
  for (const std::string& name : added) {
    const NormalMethod method = method_for_skinning(name, "--methods", skinning);
    if (method != NormalMethod::kExact &&
        std::find(methods.begin(), methods.end(), method) == methods.end())
      methods.push_back(method);
  }
  return methods;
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

}  // namespace skinray
