// The summary at the top of a report, in plain words and as JSON (summary.json): the time and
// region shown, how much of the visible surface each approximation gets wrong by more than 5 and
// 15 degrees there, flipped normals, which method to use (renderer/method_verdict.h), and how
// the report was made (command line, version, date).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "renderer/figures/compare_still.h"
#include "renderer/method_verdict.h"
#include "scenes/character_request.h"
#include "skinning/angle_error.h"
#include "skinning/method_agreement.h"

namespace skinray {

// What "visible surface" means in the summary, said once for the page and the JSON.
inline constexpr const char* kVisibleSurfaceDefinition =
    "the pixels of the comparison still's full view that hit a smooth (not flat-shaded) part of "
    "the character, each pixel's error the angle of the method's interpolated normal to the exact "
    "one averaged over its samples' hits (the still's focus candidates count the same pixels)";

// One approximation (or group of approximations that give the same normals) at the time shown.
struct SummaryApproximation {
  NormalMethod method = NormalMethod::kEq2;
  std::string label;          // "eq3 = blended" for a group
  JointVisibleError visible;  // over the visible surface (MethodVisibleError::total)
  AngleErrorStats vertices;   // against exact over every vertex (what `stats` prints)
  double visible_share(double pixels) const;  // helper: pixels / visible.pixels (0 when none)
};

struct ReportSummary {
  double time = 0.0;
  TimeRule time_rule = TimeRule::kNone;
  std::string animation;               // LoadedCharacter::animation_label
  std::optional<CloseUpFocus> region;  // the still's close-up joint; none without one
  std::vector<SummaryApproximation> approximations;
  // MethodAgreement::flipped of the approximations above.
  std::vector<std::pair<NormalMethod, std::vector<FlippedRegion>>> flipped;
  MethodVerdict verdict;
  std::string rule;                         // verdict_rule
  std::string command_line, version, date;  // date: UTC, ISO 8601
};

// The summary of a report's still: `approximations` one per group (one_per_group), each matched
// with its tally in `still.visible` (CompareStillOptions::visible_methods must hold every one).
ReportSummary report_summary(const LoadedCharacter& loaded, const CompareStill& still,
                             const CharacterErrorStats& stats, const MethodAgreement& agreement,
                             const std::vector<LabelledMethod>& approximations);

// {"time", "time_rule", "animation", "region": {"joint", "index"} or null, "visible_surface":
// {"definition", "pixels"}, "approximations": [{"method", "label", "visible_over_5",
// "visible_over_15", "visible_over_90" (shares of the visible surface), "vertices_over_5",
// "vertices_over_15", "vertices_over_90", "p95_deg", "max_deg" (over every vertex, as `stats`)}],
// "flipped" (flipped_to_json), "verdict": {"method", "worst", "worst_share", "share_limit",
// "angle_deg", "rule", "reason"}, "command_line", "version", "date"}.
nlohmann::ordered_json summary_to_json(const ReportSummary& summary, const Character& character);

// The summary in plain words, one paragraph each: when and where, the verdict, flipped normals.
std::vector<std::string> summary_paragraphs(const ReportSummary& summary,
                                            const Character& character, SkinningModel skinning);

// The current time, UTC, ISO 8601 to the second: "2026-12-24T08:52:38Z".
std::string utc_now_iso8601();

}  // namespace skinray
