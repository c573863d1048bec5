#include "renderer/tracing/tone_curve.h"

#include <algorithm>
#include <string>

#include "skinning/base/input_error.h"

namespace skinray {

std::string_view tone_curve_name(ToneCurveKind kind) {
  return kind == ToneCurveKind::kShoulder ? "shoulder" : "none";
}

ToneCurveKind parse_tone_curve(std::string_view name) {
  for (const ToneCurveKind kind : {ToneCurveKind::kShoulder, ToneCurveKind::kNone})
    if (name == tone_curve_name(kind)) return kind;
  throw InputError("--tone " + std::string(name) + ": expected shoulder or none");
}

ToneCurve make_tone_curve(ToneCurveKind kind, float exposure, float brightest) {
  // A white point of 1 makes the shoulder the identity (g(t) = t when w = 1): where nothing
  // can pass 1, nothing is compressed.
  return {.kind = kind,
          .exposure = exposure,
          .white = std::max(1.0f, kToneWhiteMargin * exposure * brightest)};
}

}  // namespace skinray
