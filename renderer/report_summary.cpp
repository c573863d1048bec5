#include "renderer/report_summary.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>

#include "renderer/study_json.h"
#include "skinning/joint_regions.h"

namespace skinray {

double SummaryApproximation::visible_share(double pixels) const {
  return visible.pixels > 0.0 ? pixels / visible.pixels : 0.0;
}

ReportSummary report_summary(const LoadedCharacter& loaded, const CompareStill& still,
                             const CharacterErrorStats& stats, const MethodAgreement& agreement,
                             const std::vector<LabelledMethod>& approximations) {
  ReportSummary summary;
  summary.time = loaded.time;
  summary.time_rule = loaded.time_rule;
  summary.animation = loaded.animation_label;
  summary.region = still.focus;
  std::vector<ApproximationShare> shares;
  for (const auto& [method, label] : approximations) {
    SummaryApproximation& row = summary.approximations.emplace_back();
    row.method = method;
    row.label = label;
    row.vertices = stats.vs_exact[method_index(method)];
    const auto tally =
        std::find_if(still.visible.begin(), still.visible.end(),
                     [m = method](const MethodVisibleError& v) { return v.method == m; });
    if (tally == still.visible.end())
      throw std::invalid_argument("report_summary: no visible tally of " +
                                  std::string(method_name(method)));
    row.visible = tally->total;
    shares.push_back({method, row.visible_share(row.visible.pixels_over_15)});
    // Flipped normals of the approximations shown (one per group of agreeing methods).
    for (const auto& flipped : agreement.flipped)
      if (flipped.first == method) summary.flipped.push_back(flipped);
  }
  summary.verdict = choose_method(shares, loaded.skinning);
  summary.rule = verdict_rule(loaded.skinning);
  return summary;
}

nlohmann::ordered_json summary_to_json(const ReportSummary& summary, const Character& character) {
  nlohmann::ordered_json doc;
  doc["time"] = summary.time;
  doc["time_rule"] = time_rule_name(summary.time_rule);
  doc["animation"] = summary.animation;
  doc["region"] = summary.region ? nlohmann::ordered_json{{"joint", summary.region->joint},
                                                          {"index", summary.region->node}}
                                 : nlohmann::ordered_json(nullptr);
  const double pixels =
      summary.approximations.empty() ? 0.0 : summary.approximations.front().visible.pixels;
  doc["visible_surface"] = {{"definition", kVisibleSurfaceDefinition}, {"pixels", pixels}};
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const SummaryApproximation& a : summary.approximations)
    rows.push_back({{"method", method_name(a.method)},
                    {"label", a.label},
                    {"visible_over_5", a.visible_share(a.visible.pixels_over_5)},
                    {"visible_over_15", a.visible_share(a.visible.pixels_over_15)},
                    {"visible_over_90", a.visible_share(a.visible.pixels_over_90)},
                    {"vertices_over_5", a.vertices.over5},
                    {"vertices_over_15", a.vertices.over15},
                    {"vertices_over_90", a.vertices.over90},
                    {"p95_deg", a.vertices.p95_deg},
                    {"max_deg", a.vertices.max_deg}});
  doc["approximations"] = rows;
  MethodAgreement flipped;
  flipped.flipped = summary.flipped;
  doc["flipped"] = flipped_to_json(flipped, character);
  doc["verdict"] = {{"method", method_name(summary.verdict.method)},
                    {"worst", method_name(summary.verdict.worst)},
                    {"worst_share", summary.verdict.worst_share},
                    {"share_limit", kExactNeededShare},
                    {"angle_deg", kVerdictAngleDeg},
                    {"rule", summary.rule},
                    {"reason", summary.verdict.reason}};
  doc["command_line"] = summary.command_line;
  doc["version"] = summary.version;
  doc["date"] = summary.date;
  return doc;
}

std::vector<std::string> summary_paragraphs(const ReportSummary& summary,
                                            const Character& character, SkinningModel skinning) {
  char time[48];
  std::snprintf(time, sizeof time, "%.3f s", summary.time);
  std::string when = "Shown: t = " + std::string(time) + " of animation " + summary.animation +
                     time_rule_note(summary.time_rule, skinning);
  if (summary.region)
    when += ", close-up of " + summary.region->joint +
            " (the joint that puts the most error of the first approximation on screen)";
  when += ".";
  std::string how_much = "Of the visible surface, more than 5 / 15 degrees from exact:";
  for (std::size_t i = 0; i < summary.approximations.size(); ++i) {
    const SummaryApproximation& a = summary.approximations[i];
    how_much += (i ? "; " : " ") + a.label + " " +
                percent_text(a.visible_share(a.visible.pixels_over_5)) + " / " +
                percent_text(a.visible_share(a.visible.pixels_over_15));
  }
  how_much += ". The visible surface: " + std::string(kVisibleSurfaceDefinition) + ".";
  std::string flipped = "Flipped normals (more than 90 degrees from exact): ";
  if (summary.flipped.empty()) flipped += "none.";
  for (std::size_t i = 0; i < summary.flipped.size(); ++i) {
    const NormalMethod method = summary.flipped[i].first;
    const auto shown =
        std::find_if(summary.approximations.begin(), summary.approximations.end(),
                     [method](const SummaryApproximation& a) { return a.method == method; });
    flipped += (i ? "; " : "") + flipped_summary(character, method, summary.flipped[i].second);
    if (shown != summary.approximations.end())
      flipped += shown->visible.pixels_over_90 > 0.0
                     ? " (" + percent_text(shown->visible_share(shown->visible.pixels_over_90)) +
                           " of the visible surface)"
                     : " (none of them seen in the still)";
    if (i + 1 == summary.flipped.size()) flipped += ".";
  }
  const std::string verdict =
      "Use " + std::string(method_name(summary.verdict.method)) +
      (summary.verdict.reason.empty() ? "" : ": " + summary.verdict.reason) +
      ". The rule: " + summary.rule + ".";
  return {verdict, when, how_much, flipped};
}

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

}  // namespace skinray
