// `skinray stats`: how far each normal method is from the exact one and from the posed mesh's
// own normals, as an aligned table or as JSON with stable keys.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/method_help.h"
#include "renderer/figures/compare_still.h"
#include "renderer/figures/error_charts.h"
#include "renderer/figures/plot.h"
#include "renderer/parallel.h"
#include "renderer/study_json.h"
#include "scenes/atomic_file.h"
#include "skinning/angle_error.h"
#include "skinning/baked_exact.h"
#include "skinning/base/printable.h"
#include "skinning/error_over_time.h"
#include "skinning/joint_error_stats.h"
#include "skinning/joint_regions.h"
#include "skinning/method_agreement.h"
#include "skinning/morph_targets.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

struct StatsOptions {
  CharacterRequest character;
  ReferenceOptions reference;
  bool json = false;
  bool by_joint = false;
  std::string rank_by;    // empty: the model's first compared method (lbs eq2, dqs rotation)
  int over_time = 0;      // samples; 0: none
  std::string plot;       // .svg or .png; empty: none
  bool tangents = false;  // tangent frames for every textured primitive, not only normal-mapped
  bool quiet = false;
  bool baked = false;  // the file's baked exact-normal data against skinray's exact normals
};

// --baked: the normals a vertex shader computes from the file's baked data (baked_exact.h) at
// the pose, against skinray's own exact normals, over the parts that carry such data.
struct BakedCheck {
  std::size_t parts = 0;
  std::string precision;
  AngleErrorStats vs_exact;
};

BakedCheck check_baked(const LoadedCharacter& loaded, const PosedCharacter& posed) {
  const Character& character = loaded.character;
  const FramePose pose = sample_frame_pose(character, loaded.animation, loaded.time,
                                           SkinningModel::kLinearBlend, posed.origin);
  BakedCheck check;
  std::vector<double> angles;
  for (std::size_t p = 0; p < character.parts.size(); ++p) {
    const RestMesh& mesh = character.parts[p].mesh;
    if (!mesh.baked_exact || character.parts[p].skin < 0) continue;
    ++check.parts;
    check.precision = mesh.baked_exact->precision;
    const std::vector<glm::vec3> normals =
        baked_exact_normals(mesh, pose.part_bones[p], part_label(character, p));
    const Vec3Soa& exact = posed.parts[p].normals[method_index(NormalMethod::kExact)];
    for (std::size_t v = 0; v < normals.size() && v < exact.size(); ++v)
      angles.push_back(normals[v] == glm::vec3(0.0f)
                           ? 180.0
                           : angle_degrees(glm::dvec3(normals[v]), glm::dvec3(exact[v])));
  }
  if (check.parts == 0)
    throw InputError(character.source +
                     ": --baked: no skinned primitive carries baked exact-normal data (skinray "
                     "bake writes it)");
  check.vs_exact = summarize_angles(angles);
  return check;
}

constexpr std::size_t kJointsShown = 10;
constexpr int kChartWidth = 560, kChartHeight = 400;  // each chart of --plot

// The format --plot's extension names; throws InputError for any other.
ChartFormat plot_format(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".svg") return ChartFormat::kSvg;
  if (extension == ".png") return ChartFormat::kPng;
  throw InputError("--plot '" + path + "': the file must end in .svg or .png");
}

// One line per joint, worst first: p95 / max against exact of every method but exact.
void print_joints(const std::vector<JointErrorStats>& joints, NormalMethod rank_by,
                  std::span<const NormalMethod> methods) {
  std::printf(
      "\nWorst joints by %s p95 against exact (%zu of %zu; a joint's region: the vertices "
      "whose largest weight is on it), p95 / max degrees\n",
      std::string(method_name(rank_by)).c_str(), std::min(kJointsShown, joints.size()),
      joints.size());
  std::printf("  %-24s %5s %8s", "joint", "node", "vertices");
  for (NormalMethod m : methods)
    if (m != NormalMethod::kExact) std::printf(" %15s", std::string(method_name(m)).c_str());
  std::printf(" %7s\n", ">15");
  for (std::size_t j = 0; j < std::min(kJointsShown, joints.size()); ++j) {
    const JointErrorStats& joint = joints[j];
    std::printf("  %-24s %5d %8zu", joint.name.c_str(), joint.node, joint.vertices);
    for (NormalMethod m : methods)
      if (m != NormalMethod::kExact)
        std::printf(" %7.3f/%7.3f", joint.vs_exact[method_index(m)].p95_deg,
                    joint.vs_exact[method_index(m)].max_deg);
    std::printf(" %6.2f%%\n", 100.0 * joint.vs_exact[method_index(rank_by)].over15);
  }
}

// The time of each method's worst p95 against exact (exact itself is 0 throughout).
void print_over_time(const std::vector<TimeErrorStats>& over_time,
                     std::span<const NormalMethod> methods) {
  std::printf("\nOver time   %zu times from %.4f to %.4f s: worst p95 against exact\n",
              over_time.size(), over_time.front().time, over_time.back().time);
  for (NormalMethod m : methods) {
    if (m == NormalMethod::kExact) continue;
    const int i = method_index(m);
    const auto worst = std::max_element(over_time.begin(), over_time.end(),
                                        [i](const TimeErrorStats& a, const TimeErrorStats& b) {
                                          return a.vs_exact[i].p95_deg < b.vs_exact[i].p95_deg;
                                        });
    std::printf("  %-11s %9.4f deg at %.4f s\n", std::string(method_name(m)).c_str(),
                worst->vs_exact[i].p95_deg, worst->time);
  }
}

// One row per method, methods that give the same normals (`agreeing`, agreeing_methods) in one
// row named by all of them ("eq3 = blended").
void print_table(const char* title, const std::array<AngleErrorStats, kMethodCount>& stats,
                 std::span<const NormalMethod> methods,
                 const std::vector<std::vector<NormalMethod>>& agreeing) {
  const std::vector<LabelledMethod> rows = one_per_group(methods, agreeing);
  int width = 11;
  for (const LabelledMethod& row : rows) width = std::max(width, int(row.label.size()));
  std::printf("\n%s\n", title);
  std::printf("  %-*s %9s %9s %9s %9s %7s %7s %7s %7s\n", width, "method", "mean", "rms", "p95",
              "max", ">5", ">15", ">30", ">90");
  for (const auto& [method, label] : rows) {
    const AngleErrorStats& s = stats[method_index(method)];
    std::printf("  %-*s %9.4f %9.4f %9.4f %9.4f %6.2f%% %6.2f%% %6.2f%% %6.2f%%\n", width,
                label.c_str(), s.mean_deg, s.rms_deg, s.p95_deg, s.max_deg, 100.0 * s.over5,
                100.0 * s.over15, 100.0 * s.over30, 100.0 * s.over90);
  }
}

void run_stats(const StatsOptions& options) {
  // Options and the plot's path are checked before any work.
  const SkinningModel skinning = options.character.skinning();
  const std::span<const NormalMethod> methods = skinning_methods(skinning);
  const Reference reference = parse_reference(options.reference);
  const NormalMethod rank_by = options.rank_by.empty()
                                   ? default_compared_methods(skinning).front()
                                   : method_for_skinning(options.rank_by, "--rank-by", skinning);
  std::optional<ChartFormat> plot;
  if (!options.plot.empty()) {
    plot = plot_format(options.plot);
    const AtomicOutput probe(options.plot);  // throws InputError for a missing or bad folder
  }
  CharacterRequest character_options = options.character;
  // stats draws nothing: only the normal maps are decoded (mapped.<m>.vs_exact samples them).
  character_options.base_color_textures = false;
  character_options.all_tangents = options.tangents;
  LoadedCharacter loaded = load_character(character_options);
  print_load_warnings(loaded, options.quiet);
  const Character& character = loaded.character;
  if (options.over_time > 0 && loaded.animation < 0)
    throw InputError("--over-time: '" + loaded.label + "' has no animation (rest pose only)");
  const PreparedCharacter prepared = prepare_for_reference(loaded, reference);
  prepared.check_has_triangles();  // no 0.0000-degree statistics of nothing
  resolve_worst_time(loaded, prepared, tbb_ranges());
  const PosedCharacter posed =
      pose_at(prepared, loaded.animation, loaded.time, methods_with_reference(methods, reference),
              tbb_ranges(), skinning, /*tangents=*/true);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, methods);
  if (options.baked && skinning != SkinningModel::kLinearBlend)
    throw InputError("--baked: the baked data is linear blend skinning's (--skinning lbs)");
  std::optional<BakedCheck> baked;
  if (options.baked) baked = check_baked(loaded, posed);
  std::vector<JointErrorStats> joints;
  if (options.by_joint) joints = joint_error_stats(prepared, posed, methods, rank_by);
  // Which methods give the same normals here (one row and one curve each), and where each flips.
  const MethodAgreement agreement = method_agreement(prepared, posed, methods);
  const std::vector<std::vector<NormalMethod>>& agreeing = agreement.groups;
  std::vector<TimeErrorStats> over_time;
  if (options.over_time > 0)
    over_time = error_over_time(prepared, loaded.animation, options.over_time, methods,
                                tbb_ranges(), skinning);
  if (plot) {
    std::vector<Chart> charts = {
        angle_cdf_chart(prepared, posed, methods, NormalMethod::kExact, agreeing),
        angle_cdf_chart(prepared, posed, methods, NormalMethod::kRecomputed, agreeing)};
    if (stats.has_limit)
      charts.push_back(angle_cdf_chart(prepared, posed, methods, NormalMethod::kLimit, agreeing));
    if (!over_time.empty()) charts.push_back(p95_over_time_chart(over_time, methods));
    const std::string model_note = skinning == SkinningModel::kLinearBlend
                                       ? ""
                                       : " (" + std::string(skinning_name(skinning)) + ")";
    for (Chart& chart : charts) chart.title = loaded.label + model_note + ": " + chart.title;
    const std::string bytes = encode_charts(charts, *plot, kChartWidth, kChartHeight);
    write_file_atomically(options.plot, bytes_of(bytes));
  }
  PrepareTotals totals;
  for (const PreparedMesh& part : prepared.parts) totals.add(part.report);

  if (options.json) {
    nlohmann::ordered_json doc = stats_document(options.character, loaded, prepared, posed, stats,
                                                joints, over_time, agreement);
    if (baked)
      doc["baked"] = {{"parts", baked->parts},
                      {"precision", baked->precision},
                      {"vs_exact", angle_stats_to_json(baked->vs_exact)}};
    // Written and flushed here: a full disk's error is then the one the write met (main's last
    // flush sees only the stream's error flag once a larger document was written in parts).
    const std::string text = doc.dump(2) + "\n";
    errno = 0;
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
      throw InputError(std::string("standard output: cannot write: ") +
                       std::strerror(errno ? errno : EIO));
    return;
  }

  std::printf("scene       %s (%s)\n", loaded.label.c_str(), character.source.c_str());
  std::printf("animation   %s, time %.4f s%s\n", loaded.animation_label.c_str(), loaded.time,
              time_rule_note(loaded.time_rule, loaded.skinning).c_str());
  std::printf("skinning    %s (%s)\n", std::string(skinning_name(skinning)).c_str(),
              std::string(skinning_description(skinning)).c_str());
  const std::string morphs =
      morph_weights_text(morph_weights_at(character, loaded.animation, loaded.time));
  if (!morphs.empty()) std::printf("morphs      %s\n", morphs.c_str());
  if (stats.has_morphs)
    std::printf(
        "morph normal error  %.3g mean, %.3g p99, %.3g max degrees over %zu morphing vertices "
        "(the blended rest normal against the morphed surface's, before skinning)\n",
        stats.morph_normal_error.mean_deg, stats.morph_normal_error.p99_deg,
        stats.morph_normal_error.max_deg, stats.morph_normal_error.count);
  std::printf("vertices    %zu in %zu part(s); rest normals computed for %zu part(s)\n",
              stats.vertices, character.parts.size(), totals.computed_normal_parts);
  if (stats.flat_shaded_parts > 0)
    std::printf(
        "flat        %zu part(s) without NORMAL flat shaded (glTF 2.0): their %zu vertices are "
        "left out of the statistics (every method gives the face normal there)\n",
        stats.flat_shaded_parts, stats.flat_shaded_vertices);
  else if (std::any_of(character.parts.begin(), character.parts.end(),
                       [](const Part& part) { return flat_shaded(part, PrepareOptions{}); }))
    std::printf(
        "smoothed    parts without NORMAL are welded and smoothed (--smooth-missing-normals), "
        "not flat shaded as glTF 2.0 says\n");
  std::printf(
      "influences  %d slots per vertex (extended by zero-weight bones of the one-ring); "
      "%zu vertices capped, dropped |gradient| max %.4g, sum %.4g\n",
      totals.sum.influence_count, totals.sum.capped_vertices, totals.sum.dropped_gradient_max,
      totals.sum.dropped_gradient_sum);
  std::printf("fallbacks  ");
  for (NormalMethod method : methods)
    std::printf(" %s %zu", std::string(method_name(method)).c_str(),
                posed.fallback_vertices[method_index(method)]);
  std::printf("  (vertices with a degenerate normal, replaced by a defined one)\n");
  std::printf(
      "excluded    %zu vertices from vs recomputed (authored normal far from the face "
      "average: hard edges)\n",
      stats.excluded_from_recomputed);
  print_table(skinning == SkinningModel::kLinearBlend
                  ? "Angle to exact (eq. 1), degrees; share of vertices above 5/15/30 degrees"
                  : "Angle to exact (the DQS Jacobian), degrees; share of vertices above 5/15/30 "
                    "degrees",
              stats.vs_exact, methods, agreeing);
  print_table("Angle to recomputed (the posed mesh's face-averaged normals), degrees",
              stats.vs_recomputed, methods, agreeing);
  if (!agreement.note.empty()) std::printf("  %s\n", agreement.note.c_str());
  for (const auto& [method, regions] : agreement.flipped)
    std::printf("  flipped: %s\n", flipped_summary(character, method, regions).c_str());
  if (stats.has_limit) {
    const LimitSurfaceReport& limit = stats.limit;
    std::printf(
        "\nlimit       Loop limit surface of %zu part(s) (OpenSubdiv), %zu crease edges; rest "
        "normals %s\n",
        limit.parts, limit.crease_edges, limit.rest_normals_from_limit ? "limit" : "authored");
    std::printf(
        "excluded    %zu vertices from vs limit (%zu on creases, %zu non-manifold, %zu "
        "degenerate); %zu limit influence lists capped at %d\n",
        limit.excluded(), limit.creased, limit.non_manifold, limit.degenerate, limit.capped,
        kMaxInfluences);
    if (limit.vertices > 0 && 2 * limit.creased > limit.vertices)
      std::printf(
          "hint        most vertices lie on hard edges of the authored normals (a faceted "
          "model?): --no-limit-creases makes one smooth surface over them\n");
    if (limit.parts == 0)
      std::printf("hint        every part is flat shaded and has no limit surface\n");
    print_table("Angle to the posed limit surface, degrees", stats.vs_limit, methods, agreeing);
  }
  if (stats.has_tangents) {
    std::printf(
        "\ntangents    %zu vertices in %zu part(s) with a tangent frame (from the file, or "
        "MikkTSpace%s)\n",
        stats.tangent_vertices, stats.tangent_parts,
        options.tangents ? " for every textured primitive" : " for normal maps");
    print_table("Tangent angle to exact's (J t), degrees", stats.tangents_vs_exact, methods, {});
    if (stats.has_mapped) {
      std::printf("\nnormal maps %zu vertices in %zu part(s), the map sampled at each vertex\n",
                  stats.mapped_vertices, stats.mapped_parts);
      print_table("Normal-mapped normal angle to exact's (cof(J) m'), degrees",
                  stats.mapped_vs_exact, methods, {});
    }
  } else if (!options.tangents &&
             std::any_of(character.parts.begin(), character.parts.end(), [](const Part& part) {
               return !part.mesh.uvs.empty() && !part.mesh.normals.empty();
             })) {
    std::printf(
        "\ntangents    no part has a normal map or TANGENT: --tangents generates frames for "
        "every textured primitive\n");
  }
  if (baked)
    std::printf(
        "\nbaked       %zu vertices in %zu part(s), gradients %s: the baked data's normals (as a "
        "vertex shader computes them) against exact: mean %.3g, p99 %.3g, max %.3g degrees\n",
        baked->vs_exact.count, baked->parts, printable(baked->precision).c_str(),
        baked->vs_exact.mean_deg, baked->vs_exact.p99_deg, baked->vs_exact.max_deg);
  if (options.by_joint) print_joints(joints, rank_by, methods);
  if (!over_time.empty()) print_over_time(over_time, methods);
  if (plot) std::printf("\nplot        %s\n", options.plot.c_str());
}

}  // namespace

void add_stats_command(CLI::App& app) {
  auto options = std::make_shared<StatsOptions>();
  CLI::App* command = app.add_subcommand(
      "stats",
      "Angle error of each normal method (" + all_methods_text() +
          ")\nagainst the exact normal and against the posed mesh's recomputed normals (and with\n"
          "--reference limit against the posed limit surface): mean, RMS, 95th percentile and\n"
          "max in degrees, and the share of vertices above 5, 15 and 30 degrees.");
  add_character_options(*command, options->character);
  add_quiet_flag(*command, options->quiet);
  add_reference_options(*command, options->reference);
  command->add_flag(
      "--json", options->json,
      "print JSON with stable keys: skinning (lbs, dqs), "
      "methods.<method>.vs_exact|vs_recomputed|vs_limit (the skinning's methods; "
      "vs_limit and limit_surface when the limit surface is built: --reference limit "
      "or --rest-normals limit)."
      "{mean_deg, rms_deg, p95_deg, max_deg, over5, over15, over30, over90}, vertices, "
      "scene, time, fallbacks.<method>, dropped_gradient.{vertices, max, sum}, "
      "flat_shaded_parts, flat_shaded_vertices, smooth_missing_normals, rest_normals; with "
      "morph targets morph.weights[] {node, name, targets[] {name, weight}} and "
      "morph.normal_error (null without active weights); with "
      "--by-joint joints[] {name, index, vertices, methods.<method>.vs_exact|"
      "vs_recomputed|vs_limit}, worst first; with --over-time over_time[] {time, "
      "methods.<method>.vs_exact}");
  command->add_flag("--tangents", options->tangents,
                    "also the tangent frames of primitives without a normal map (MikkTSpace\n"
                    "over TEXCOORD_0; vertices where mirrored UVs meet are copied): the angle\n"
                    "of each method's posed tangent to exact's");
  command->add_flag("--baked", options->baked,
                    "a file baked by skinray bake: the normals its baked data gives (as a vertex "
                    "shader computes them) against skinray's own exact normals; JSON baked "
                    "{parts, precision, vs_exact}");
  command->add_flag("--by-joint", options->by_joint,
                    "per-joint errors: each joint's region is the vertices whose largest weight "
                    "is on it; prints the 10 worst joints (by p95 against exact of --rank-by); "
                    "JSON lists every joint");
  command
      ->add_option("--rank-by", options->rank_by,
                   "with --by-joint: the method whose p95 against exact ranks the joints "
                   "(default " +
                       first_compared_text() + ")")
      ->type_name("METHOD");
  command
      ->add_option("--over-time", options->over_time,
                   "N >= 2 evenly spaced times over the animation, from its start to its end "
                   "inclusive: the statistics against exact at each, and the time of each "
                   "method's worst p95 (a model without animation is an error); N is 32 when "
                   "left out")
      ->type_name("[N]")
      ->expected(0, 1)
      ->default_str("32")
      ->check(CLI::Range(2, 100000));
  command
      ->add_option("--plot", options->plot,
                   "write charts side by side to FILE.svg or FILE.png: the cumulative share of "
                   "vertices under each angle error (log scale, 0.1 to 180 degrees), against "
                   "exact and against recomputed, and with --over-time the p95 over time")
      ->type_name("FILE");
  command->callback([options] { run_stats(*options); });
}

}  // namespace skinray::cli
