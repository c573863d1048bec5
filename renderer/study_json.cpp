#include "renderer/study_json.h"

#include <algorithm>
#include <array>
#include <string>

#include "scenes/builtin_characters.h"
#include "skinning/joint_regions.h"
#include "skinning/morph_targets.h"

namespace skinray {

nlohmann::ordered_json angle_stats_to_json(const AngleErrorStats& s) {
  return {{"count", s.count},     {"mean_deg", s.mean_deg}, {"rms_deg", s.rms_deg},
          {"p95_deg", s.p95_deg}, {"p99_deg", s.p99_deg},   {"max_deg", s.max_deg},
          {"over5", s.over5},     {"over15", s.over15},     {"over30", s.over30},
          {"over90", s.over90}};
}

nlohmann::ordered_json limit_surface_to_json(const LimitSurfaceReport& report) {
  return {{"scheme", "loop"},
          {"parts", report.parts},
          {"vertices", report.vertices},
          {"crease_edges", report.crease_edges},
          {"excluded", report.excluded()},
          {"excluded_creased", report.creased},
          {"excluded_non_manifold", report.non_manifold},
          {"excluded_degenerate", report.degenerate},
          {"capped", report.capped}};
}

nlohmann::ordered_json joints_to_json(std::span<const JointErrorStats> joints,
                                      std::span<const NormalMethod> methods) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const JointErrorStats& joint : joints) {
    nlohmann::ordered_json per_method = nlohmann::ordered_json::object();
    for (NormalMethod m : methods) {
      nlohmann::ordered_json& entry = per_method[std::string(method_name(m))] = {
          {"vs_exact", angle_stats_to_json(joint.vs_exact[method_index(m)])},
          {"vs_recomputed", angle_stats_to_json(joint.vs_recomputed[method_index(m)])}};
      if (joint.has_limit) entry["vs_limit"] = angle_stats_to_json(joint.vs_limit[method_index(m)]);
    }
    list.push_back({{"name", joint.name},
                    {"index", joint.node},
                    {"vertices", joint.vertices},
                    {"methods", per_method}});
  }
  return list;
}

nlohmann::ordered_json over_time_to_json(std::span<const TimeErrorStats> over_time,
                                         std::span<const NormalMethod> methods) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const TimeErrorStats& at : over_time) {
    nlohmann::ordered_json per_method = nlohmann::ordered_json::object();
    for (NormalMethod m : methods)
      per_method[std::string(method_name(m))] = {
          {"vs_exact", angle_stats_to_json(at.vs_exact[method_index(m)])}};
    list.push_back({{"time", at.time}, {"methods", per_method}});
  }
  return list;
}

nlohmann::ordered_json morph_to_json(const LoadedCharacter& loaded,
                                     const CharacterErrorStats& stats) {
  nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
  for (const NodeMorphWeights& node :
       morph_weights_at(loaded.character, loaded.animation, loaded.time)) {
    nlohmann::ordered_json targets = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < node.weights.size(); ++k)
      targets.push_back({{"name", node.target_names[k]}, {"weight", node.weights[k]}});
    nodes.push_back({{"node", node.node}, {"name", node.node_name}, {"targets", targets}});
  }
  nlohmann::ordered_json morph;
  morph["weights"] = nodes;
  morph["normal_error"] =
      stats.has_morphs ? angle_stats_to_json(stats.morph_normal_error) : nlohmann::ordered_json();
  return morph;
}

nlohmann::ordered_json stats_to_json(const LoadedCharacter& loaded, const PosedCharacter& posed,
                                     const CharacterErrorStats& stats,
                                     std::span<const NormalMethod> methods) {
  nlohmann::ordered_json doc;
  doc["model"] = loaded.label;
  doc["source"] = loaded.character.source;
  doc["animation"] = loaded.animation_label;
  doc["time"] = loaded.time;
  doc["time_rule"] = std::string(time_rule_name(loaded.time_rule));
  doc["warnings"] = load_warnings(loaded.character);
  doc["skinning"] = std::string(skinning_name(loaded.skinning));
  doc["vertices"] = stats.vertices;
  doc["excluded_from_recomputed"] = stats.excluded_from_recomputed;
  // Primitives without NORMAL are flat shaded (glTF 2.0) and left out of the statistics.
  doc["flat_shaded_parts"] = stats.flat_shaded_parts;
  doc["flat_shaded_vertices"] = stats.flat_shaded_vertices;
  doc["smooth_missing_normals"] = loaded.prepare_options.smooth_missing_normals;
  doc["rest_normals"] = stats.limit.rest_normals_from_limit ? "limit" : "authored";
  if (stats.limit.parts > 0 || stats.has_limit)
    doc["limit_surface"] = limit_surface_to_json(stats.limit);
  nlohmann::ordered_json per_method = nlohmann::ordered_json::object();
  for (NormalMethod m : methods) {
    const int i = method_index(m);
    nlohmann::ordered_json entry = {{"vs_exact", angle_stats_to_json(stats.vs_exact[i])},
                                    {"vs_recomputed", angle_stats_to_json(stats.vs_recomputed[i])}};
    if (stats.has_limit) entry["vs_limit"] = angle_stats_to_json(stats.vs_limit[i]);
    entry["fallback_vertices"] = posed.fallback_vertices[i];
    per_method[std::string(method_name(m))] = entry;
  }
  doc["methods"] = per_method;
  const bool morphs = std::any_of(loaded.character.nodes.begin(), loaded.character.nodes.end(),
                                  [](const Node& n) { return !n.morph_weights.empty(); });
  if (morphs) doc["morph"] = morph_to_json(loaded, stats);
  // {vertices, parts, <m>: {vs_exact}} of a per-vertex statistic over some parts.
  const auto against_exact = [&](std::size_t vertices, std::size_t parts,
                                 const std::array<AngleErrorStats, kMethodCount>& vs_exact) {
    nlohmann::ordered_json out;
    out["vertices"] = vertices;
    out["parts"] = parts;
    for (NormalMethod m : methods)
      out[std::string(method_name(m))] = {
          {"vs_exact", angle_stats_to_json(vs_exact[method_index(m)])}};
    return out;
  };
  // tangents.<m>.vs_exact: the angle of each method's posed tangent to exact's (J t).
  if (stats.has_tangents)
    doc["tangents"] =
        against_exact(stats.tangent_vertices, stats.tangent_parts, stats.tangents_vs_exact);
  // mapped.<m>.vs_exact: the angle of each method's normal-mapped normal to exact's.
  if (stats.has_mapped)
    doc["mapped"] = against_exact(stats.mapped_vertices, stats.mapped_parts, stats.mapped_vs_exact);
  return doc;
}

nlohmann::ordered_json stats_document(const CharacterRequest& options,
                                      const LoadedCharacter& loaded,
                                      const PreparedCharacter& prepared,
                                      const PosedCharacter& posed, const CharacterErrorStats& stats,
                                      std::span<const JointErrorStats> joints,
                                      std::span<const TimeErrorStats> over_time,
                                      const MethodAgreement& agreement) {
  PrepareTotals totals;
  for (const PreparedMesh& part : prepared.parts) totals.add(part.report);
  const std::span<const NormalMethod> methods = skinning_methods(loaded.skinning);
  nlohmann::ordered_json doc = stats_to_json(loaded, posed, stats, methods);
  doc["scene"] = loaded.label;
  if (options.model.empty())
    doc["resolution"] = options.resolution > 0 ? options.resolution : kDefaultBuiltinResolution;
  nlohmann::ordered_json fallbacks = nlohmann::ordered_json::object();
  for (NormalMethod method : methods)
    fallbacks[std::string(method_name(method))] = posed.fallback_vertices[method_index(method)];
  doc["fallbacks"] = fallbacks;
  doc["dropped_gradient"] = {{"vertices", totals.sum.capped_vertices},
                             {"max", totals.sum.dropped_gradient_max},
                             {"sum", totals.sum.dropped_gradient_sum}};
  doc["influences_per_vertex"] = totals.sum.influence_count;
  if (!joints.empty()) doc["joints"] = joints_to_json(joints, methods);
  if (!over_time.empty()) doc["over_time"] = over_time_to_json(over_time, methods);
  add_agreement(doc, agreement, *prepared.character);
  return doc;
}

namespace {

// [["eq3", "blended"]]: the groups of several methods.
nlohmann::ordered_json same_normals_to_json(const std::vector<std::vector<NormalMethod>>& groups) {
  nlohmann::ordered_json same = nlohmann::ordered_json::array();
  for (const std::vector<NormalMethod>& group : groups) {
    if (group.size() < 2) continue;
    nlohmann::ordered_json names = nlohmann::ordered_json::array();
    for (NormalMethod m : group) names.push_back(std::string(method_name(m)));
    same.push_back(names);
  }
  return same;
}

}  // namespace

void add_agreement(nlohmann::ordered_json& doc, const MethodAgreement& agreement,
                   const Character& character) {
  doc["rigid_skin"] = agreement.rigid_skin;
  doc["same_normals"] = same_normals_to_json(agreement.groups);
  doc["agreement"] = agreement.note;
  doc["flipped"] = flipped_to_json(agreement, character);
}

nlohmann::ordered_json flipped_to_json(const MethodAgreement& agreement,
                                       const Character& character) {
  nlohmann::ordered_json where = nlohmann::ordered_json::object();
  for (const auto& [method, regions] : agreement.flipped) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const FlippedRegion& region : regions)
      list.push_back({{"joint", joint_label(character, region.node)},
                      {"index", region.node},
                      {"vertices", region.vertices}});
    where[std::string(method_name(method))] = list;
  }
  return where;
}

nlohmann::ordered_json visible_error_to_json(const JointVisibleError& joint,
                                             const Character& character) {
  return {{"joint", joint_label(character, joint.node)}, {"index", joint.node},
          {"visible_error", joint.visible_error},        {"pixels", joint.pixels},
          {"pixels_over_5", joint.pixels_over_5},        {"pixels_over_15", joint.pixels_over_15},
          {"pixels_over_90", joint.pixels_over_90}};
}

nlohmann::ordered_json focus_to_json(const CompareStill& still, const Character& character,
                                     glm::dvec3 origin) {
  const std::optional<CloseUpFocus>& focus = still.focus;
  nlohmann::ordered_json candidates = nlohmann::ordered_json::array();
  for (const JointVisibleError& joint : still.candidates)
    candidates.push_back(visible_error_to_json(joint, character));
  if (!focus) {
    if (still.no_focus_reason.empty() && still.candidates.empty()) return nullptr;  // none asked
    return {{"joint", nullptr}, {"reason", still.no_focus_reason}, {"candidates", candidates}};
  }
  const Bounds r{glm::vec3(glm::dvec3(focus->region.lo) + origin),
                 glm::vec3(glm::dvec3(focus->region.hi) + origin)};  // in world space
  const Camera& close_up = still.close_up->camera;
  nlohmann::ordered_json doc = {
      {"joint", focus->joint},
      {"index", focus->node},
      {"region", {{"lo", {r.lo.x, r.lo.y, r.lo.z}}, {"hi", {r.hi.x, r.hi.y, r.hi.z}}}},
      {"visible_vertices", focus->visible_vertices},
      // The close-up's part of the full view's field, [0,1]^2 (x right, y down).
      {"window",
       {{"lo", {close_up.window_lo.x, close_up.window_lo.y}},
        {"hi", {close_up.window_hi.x, close_up.window_hi.y}}}}};
  if (focus->visible) {
    doc["visible_error"] = focus->visible->visible_error;
    doc["pixels_over_5"] = focus->visible->pixels_over_5;
    doc["pixels_over_15"] = focus->visible->pixels_over_15;
    doc["pixels_over_90"] = focus->visible->pixels_over_90;
  }
  // The method that ranks the joints first, then every compared method.
  if (!focus->methods.empty()) {
    doc["method"] = std::string(method_name(focus->methods[0].method));
    doc["p95_deg"] = focus->methods[0].vs_exact.p95_deg;
    doc["max_deg"] = focus->methods[0].vs_exact.max_deg;
  }
  nlohmann::ordered_json methods = nlohmann::ordered_json::object();
  for (const FocusMethodStats& m : focus->methods)
    methods[std::string(method_name(m.method))] = {{"mean_deg", m.vs_exact.mean_deg},
                                                   {"p95_deg", m.vs_exact.p95_deg},
                                                   {"max_deg", m.vs_exact.max_deg}};
  doc["methods"] = methods;
  doc["candidates"] = candidates;
  return doc;
}

namespace {

// The still's settings, first in a compare JSON's "render" block.
nlohmann::ordered_json render_header(const RenderSettings& settings, const std::string& image) {
  return {{"image", image},
          {"panel_width", settings.width},
          {"panel_height", settings.height},
          {"size", settings.auto_size ? "auto" : "fixed"},
          {"spp", settings.spp}};
}

// Where the still is seen from, when a facing rule chose it (null: --azimuth as given).
nlohmann::ordered_json facing_to_json(const std::optional<FacingChoice>& facing) {
  if (!facing) return nullptr;
  return {{"rule", std::string(facing_name(facing->rule))},
          {"side", facing->side},
          {"azimuth_deg", facing->azimuth_deg},
          {"front_azimuth_deg", facing->front_azimuth_deg},
          {"why", facing->why}};
}

// The shaded panels' display curve (renderer/tracing/tone_curve.h), null without shaded panels.
nlohmann::ordered_json tone_to_json(const std::optional<ToneCurve>& tone) {
  if (!tone) return nullptr;
  nlohmann::ordered_json doc = {{"curve", std::string(tone_curve_name(tone->kind))},
                                {"exposure", tone->exposure}};
  if (tone->kind == ToneCurveKind::kShoulder) {
    doc["knee"] = tone->knee;
    doc["white"] = tone->white;
  }
  return doc;
}

// The error panels' scale: the one drawn and how it was chosen.
void add_error_scale(nlohmann::ordered_json& render, const RenderSettings& settings,
                     double error_max_deg) {
  render["error_max_deg"] = error_max_deg;
  render["error_max"] = settings.auto_error_max ? nlohmann::ordered_json("auto")
                                                : nlohmann::ordered_json(settings.error_max_deg);
}

}  // namespace

nlohmann::ordered_json compare_document(const LoadedCharacter& loaded, const PosedCharacter& posed,
                                        const CharacterErrorStats& stats, const CompareStill& still,
                                        const RenderSettings& settings, const std::string& image,
                                        const std::optional<FacingChoice>& facing) {
  nlohmann::ordered_json doc =
      stats_to_json(loaded, posed, stats, skinning_methods(loaded.skinning));
  nlohmann::ordered_json panels = nlohmann::ordered_json::array();
  for (const ErrorPanelStats& e : still.errors)
    panels.push_back({{"method", std::string(method_name(e.method))},
                      {"reference", std::string(method_name(e.reference))},
                      {"pixel_max_deg", e.max_deg},
                      {"pixel_mean_deg", e.mean_deg},
                      {"pixels_over_90", e.pixels_over_90}});
  nlohmann::ordered_json& render = doc["render"] = render_header(settings, image);
  render["rigid_skin"] = still.rigid_skin;
  render["same_normals"] = same_normals_to_json(still.agreeing);
  render["agreement"] = still.agreement_note;
  render["azimuth_deg"] = settings.framing.azimuth_deg;
  render["facing"] = facing_to_json(facing);
  add_error_scale(render, settings, still.error_max_deg);
  render["material"] = std::string(material_model_name(settings.shading.material));
  render["tone"] = tone_to_json(still.tone);
  render["error_panels"] = panels;
  render["focus"] = focus_to_json(still, loaded.character, posed.origin);
  if (!still.diffs.empty()) {
    nlohmann::ordered_json diffs = nlohmann::ordered_json::array();
    for (const DiffPanelStats& d : still.diffs)
      diffs.push_back({{"method", std::string(method_name(d.method))},
                       {"darkest", d.darkest},
                       {"brightest", d.brightest}});
    doc["render"]["diff_max"] = still.diff_max;
    doc["render"]["diff_panels"] = diffs;
  }
  return doc;
}

nlohmann::ordered_json compare_skinnings_document(const LoadedCharacter& first,
                                                  std::span<const SkinningStats> skinnings,
                                                  const SkinningCompareStill& still,
                                                  const RenderSettings& settings,
                                                  const std::string& image,
                                                  const std::optional<FacingChoice>& facing) {
  nlohmann::ordered_json doc;
  doc["model"] = first.label;
  doc["source"] = first.character.source;
  doc["animation"] = first.animation_label;
  doc["time"] = first.time;
  doc["time_rule"] = std::string(time_rule_name(first.time_rule));
  doc["warnings"] = load_warnings(first.character);
  nlohmann::ordered_json names = nlohmann::ordered_json::array();
  for (const SkinningStats& s : skinnings) names.push_back(std::string(skinning_name(s.skinning)));
  doc["skinning"] = names;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (std::size_t r = 0; r < skinnings.size(); ++r) {
    const SkinningStats& s = skinnings[r];
    nlohmann::ordered_json row =
        stats_to_json(first, *s.posed, *s.stats, skinning_methods(s.skinning));
    row.erase("warnings");  // the document's
    row["skinning"] = std::string(skinning_name(s.skinning));
    row["engine_method"] = std::string(method_name(engine_method(s.skinning)));
    const Bounds world = s.posed->world_bounds();
    row["bounds"] = {{"lo", {world.lo.x, world.lo.y, world.lo.z}},
                     {"hi", {world.hi.x, world.hi.y, world.hi.z}}};
    if (r < still.errors.size())
      row["error_panel"] = {{"row", r},
                            {"method", std::string(method_name(still.errors[r].method))},
                            {"pixel_max_deg", still.errors[r].max_deg},
                            {"pixel_mean_deg", still.errors[r].mean_deg}};
    rows.push_back(row);
  }
  doc["skinnings"] = rows;
  nlohmann::ordered_json& render = doc["render"] = render_header(settings, image);
  render["rows"] = skinnings.size();
  render["panels_per_row"] = 3;
  render["azimuth_deg"] = settings.framing.azimuth_deg;
  render["facing"] = facing_to_json(facing);
  add_error_scale(render, settings, still.error_max_deg);
  render["material"] = std::string(material_model_name(settings.shading.material));
  render["tone"] = tone_to_json(still.tone);
  return doc;
}

}  // namespace skinray
