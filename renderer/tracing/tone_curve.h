// The display curve of the shaded panels: linear radiance to a display value in [0, 1) that
// never clips, so that a highlight keeps its shape where it is brightest (skinray's comparisons
// are about highlight shapes). One curve for every shaded panel of a still or turntable: it
// depends on the lights and the materials, never on an image, so two panels stay comparable.
#pragma once

#include <span>
#include <string_view>

#include <glm/glm.hpp>

#include "scenes/lights.h"

namespace skinray {

enum class ToneCurveKind {
  kShoulder,  // identity up to the knee, then a Reinhard shoulder reaching 1 at the white point
  kNone,      // identity: values over 1 clip to white (the images of skinray before the curve)
};

// "shoulder" or "none"; parse_tone_curve throws InputError for any other name.
std::string_view tone_curve_name(ToneCurveKind kind);
ToneCurveKind parse_tone_curve(std::string_view name);

// y = f(exposure x), per channel, with f the identity on [0, knee] and above it
//   f(x) = knee + (1 - knee) g((x - knee) / (1 - knee)),  g(t) = t (1 + t / w^2) / (1 + t),
// w = (white - knee) / (1 - knee): the extended Reinhard curve on the part above the knee. f is
// continuous with its slope (g'(0) = 1) at the knee, increasing (g' > 0), and f(white) = 1.
struct ToneCurve {
  ToneCurveKind kind = ToneCurveKind::kShoulder;
  float exposure = 1.0f;
  float knee = 0.5f;   // display values below it are the radiance as it is
  float white = 1.0f;  // the exposed radiance shown as 1 (kShoulder; > knee)

  float operator()(float radiance) const {
    const float x = exposure * radiance;
    if (kind == ToneCurveKind::kNone || x <= knee) return x;
    const float range = 1.0f - knee;
    const float t = (x - knee) / range, w = (white - knee) / range;
    return knee + range * t * (1.0f + t / (w * w)) / (1.0f + t);
  }
  glm::vec3 operator()(glm::vec3 radiance) const {
    return {(*this)(radiance.x), (*this)(radiance.y), (*this)(radiance.z)};
  }
};

// The white point sits this factor above the brightest exposed radiance the lights can give:
// even that bound, which no real pixel reaches, shows below 1 (about 253 of 255 in sRGB).
constexpr float kToneWhiteMargin = 1.25f;

// The curve of `kind` at `exposure` for panels whose radiance never exceeds `brightest`
// (brightest_phong_radiance, renderer/tracing/phong.h).
ToneCurve make_tone_curve(ToneCurveKind kind, float exposure, float brightest);

}  // namespace skinray
