#include "renderer/method_verdict.h"

#include <cstdio>

namespace skinray {

std::string percent_text(double share) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f%%", 100.0 * share);
  return text;
}

namespace {

std::string angle_text() {
  char text[16];
  std::snprintf(text, sizeof text, "%g degrees", kVerdictAngleDeg);
  return text;
}

}  // namespace

std::string verdict_rule(SkinningModel skinning) {
  return "exact where any approximation puts more than " + percent_text(kExactNeededShare) +
         " of the visible surface (the still's pixels that hit the character) more than " +
         angle_text() + " from the exact normal at the time shown; else the engine's method (" +
         std::string(method_name(engine_method(skinning))) + ") is adequate";
}

MethodVerdict choose_method(std::span<const ApproximationShare> shares, SkinningModel skinning) {
  MethodVerdict verdict;
  for (const ApproximationShare& share : shares)
    if (verdict.worst == NormalMethod::kExact || share.share_over_15 > verdict.worst_share)
      verdict.worst = share.method, verdict.worst_share = share.share_over_15;
  const bool needed = verdict.worst_share > kExactNeededShare;
  verdict.method = needed ? NormalMethod::kExact : engine_method(skinning);
  if (verdict.worst != NormalMethod::kExact)
    verdict.reason = std::string(method_name(verdict.worst)) + " puts " +
                     percent_text(verdict.worst_share) + " of the visible surface more than " +
                     angle_text() + " off, " + (needed ? "more" : "not more") + " than " +
                     percent_text(kExactNeededShare);
  return verdict;
}

}  // namespace skinray
