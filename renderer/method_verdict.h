// Which normal method a renderer of a character should use, by one stated rule: exact where any
// approximation puts more than kExactNeededShare of the visible surface above kVerdictAngleDeg at
// the time measured, else the engine's method (linear blend: blended; dual quaternions:
// rotation) is adequate. What a report's summary says first.
#pragma once

#include <span>
#include <string>

#include "skinning/normal_methods.h"

namespace skinray {

// The share of the visible surface, and the angle to exact, beyond which an approximation is
// visibly wrong: 1% of the pixels that hit the character more than 15 degrees off.
inline constexpr double kExactNeededShare = 0.01;
inline constexpr double kVerdictAngleDeg = 15.0;

// One approximation's share (0..1) of the visible surface more than kVerdictAngleDeg from exact.
struct ApproximationShare {
  NormalMethod method = NormalMethod::kEq2;
  double share_over_15 = 0.0;
};

struct MethodVerdict {
  NormalMethod method = NormalMethod::kExact;  // what to use: exact or engine_method(skinning)
  // The approximation with the largest share (the first on a tie): the one that decided for
  // exact, or the closest call for the engine's method; kExact when `shares` is empty.
  NormalMethod worst = NormalMethod::kExact;
  double worst_share = 0.0;
  std::string reason;  // "eq2 puts 3.2% of the visible surface more than 15 degrees off"
};

// A share (0..1) as the verdict says it: "3.20%".
std::string percent_text(double share);

// The rule in words, with `skinning`'s engine method named.
std::string verdict_rule(SkinningModel skinning);

// kExact when some share is strictly above kExactNeededShare, else engine_method(skinning).
MethodVerdict choose_method(std::span<const ApproximationShare> shares, SkinningModel skinning);

}  // namespace skinray
