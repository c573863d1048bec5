// skinray report: one folder to share, index.html and its images: what the character is, the
// comparison still, the errors per joint, over the animation and as distributions, a short
// turntable, and the statistics as JSON. Written like every other output: the folder appears
// complete under its name or not at all.
#include "renderer/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "renderer/figures/close_up_thumbnail.h"
#include "renderer/figures/compare_still.h"
#include "renderer/figures/error_charts.h"
#include "renderer/figures/plot.h"
#include "renderer/figures/report_page.h"
#include "renderer/images/image_output.h"
#include "renderer/images/video_output.h"
#include "renderer/parallel.h"
#include "renderer/report_summary.h"
#include "renderer/study.h"
#include "renderer/study_json.h"
#include "renderer/study_options.h"
#include "renderer/turntable/turntable.h"
#include "scenes/atomic_file.h"
#include "skinning/angle_error.h"
#include "skinning/animation_worst_errors.h"
#include "skinning/base/input_error.h"
#include "skinning/error_over_time.h"
#include "skinning/joint_error_stats.h"
#include "skinning/joint_regions.h"
#include "skinning/method_agreement.h"
#include "skinning/morph_targets.h"

namespace skinray {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kJointsShown = 15;
constexpr int kOverTimeSamples = 32;
constexpr int kChartWidth = 560, kChartHeight = 400;
constexpr std::size_t kThumbnails = 3;     // the worst regions' close-ups shown small
constexpr int kThumbnailPanelWidth = 200;  // pixels of each of a thumbnail's two panels

// A folder this command wrote before (its index.html carries the marker), or an empty one: the
// only folders a report may replace.
bool is_earlier_report(const fs::path& folder) {
  std::ifstream in(folder / "index.html", std::ios::binary);
  std::string head(256, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find(kReportMarker) != std::string::npos;
}

// Seconds as the tables give them: 4 decimals (a worst time found between key frames).
std::string time_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", seconds);
  return text;
}

std::string degrees(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

std::string percent(double share) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f%%", 100.0 * share);
  return text;
}

std::size_t joint_count(const Character& character) {
  std::set<int> joints;
  for (const Skin& skin : character.skins) joints.insert(skin.joints.begin(), skin.joints.end());
  return joints.size();
}

// One row per method, one for the methods that give the same normals (`agreeing`).
ReportTable whole_character_table(const CharacterErrorStats& stats,
                                  std::span<const NormalMethod> methods,
                                  const std::vector<std::vector<NormalMethod>>& agreeing) {
  ReportTable table;
  table.header = {"method",   "vs exact: mean",      "p95", "max",
                  "> 15 deg", "vs recomputed: mean", "p95", "max",
                  "> 15 deg"};
  if (stats.has_limit)
    table.header.insert(table.header.end(), {"vs limit: mean", "p95", "max", "> 15 deg"});
  table.numeric.assign(table.header.size(), true);
  table.numeric[0] = false;
  for (const auto& [method, label] : one_per_group(methods, agreeing)) {
    std::vector<std::string>& row = table.rows.emplace_back();
    row.push_back(label);
    for (const auto* against : {&stats.vs_exact, &stats.vs_recomputed, &stats.vs_limit}) {
      if (against == &stats.vs_limit && !stats.has_limit) break;
      const AngleErrorStats& e = (*against)[method_index(method)];
      row.insert(row.end(),
                 {degrees(e.mean_deg), degrees(e.p95_deg), degrees(e.max_deg), percent(e.over15)});
    }
  }
  return table;
}

// The worst joints first, by the error they put on screen in the still's full view (its focus
// candidates, VisibleErrorTally: the still's close-up is the first), then those it does not see
// by p95; per joint its visible error and pixels over 5 and 15 degrees, then the vertex
// statistics: p95, max and the share above 15 degrees of `ranked` (the method that ranks them:
// lbs eq2, dqs rotation) against exact, and the p95 of every other method of the model but exact.
ReportTable joint_table(const std::vector<JointErrorStats>& joints,
                        std::span<const JointVisibleError> seen, NormalMethod ranked,
                        std::span<const NormalMethod> methods) {
  ReportTable table;
  const std::string name(method_name(ranked));
  table.header = {"joint",       name + " visible error (deg px)",
                  "px > 5 deg",  "px > 15 deg",
                  "vertices",    name + " p95",
                  name + " max", name + " > 15 deg"};
  for (NormalMethod m : methods)
    if (m != NormalMethod::kExact && m != ranked)
      table.header.push_back(std::string(method_name(m)) + " p95");
  table.numeric.assign(table.header.size(), true);
  table.numeric[0] = false;
  // The order: the seen joints as the still ranks them, then the others as `joints` does.
  std::vector<std::pair<const JointErrorStats*, const JointVisibleError*>> order;
  for (const JointVisibleError& v : seen)
    for (const JointErrorStats& joint : joints)
      if (joint.node == v.node) order.push_back({&joint, &v});
  for (const JointErrorStats& joint : joints)
    if (std::none_of(seen.begin(), seen.end(),
                     [&](const JointVisibleError& v) { return v.node == joint.node; }))
      order.push_back({&joint, nullptr});
  for (std::size_t j = 0; j < std::min(kJointsShown, order.size()); ++j) {
    const auto [joint, visible] = order[j];
    const auto& e = joint->vs_exact;
    const auto pixels = [](double p) { return std::to_string(std::llround(p)); };
    std::vector<std::string> row = {joint->name,
                                    visible ? pixels(visible->visible_error) : "not seen",
                                    visible ? pixels(visible->pixels_over_5) : "-",
                                    visible ? pixels(visible->pixels_over_15) : "-",
                                    std::to_string(joint->vertices),
                                    degrees(e[method_index(ranked)].p95_deg),
                                    degrees(e[method_index(ranked)].max_deg),
                                    percent(e[method_index(ranked)].over15)};
    for (NormalMethod m : methods)
      if (m != NormalMethod::kExact && m != ranked)
        row.push_back(degrees(e[method_index(m)].p95_deg));
    table.rows.push_back(std::move(row));
  }
  return table;
}

// One row per animation of the file at its own worst time (animation_worst_errors): its worst
// time, then per approximation group p95, max and share over 15 degrees against exact.
ReportTable animations_table(const Character& character,
                             std::span<const AnimationWorstError> animations,
                             const std::vector<LabelledMethod>& approximations) {
  ReportTable table;
  table.header = {"animation", "duration (s)", "worst time (s)"};
  for (const LabelledMethod& a : approximations)
    table.header.insert(table.header.end(),
                        {a.label + " p95", a.label + " max", a.label + " > 15 deg"});
  table.numeric.assign(table.header.size(), true);
  table.numeric[0] = false;
  for (const AnimationWorstError& row : animations) {
    const Animation& clip = character.animations[row.animation];
    std::vector<std::string>& cells = table.rows.emplace_back();
    cells = {animation_label(character, row.animation), degrees(clip.end_time()),
             time_text(row.worst.time)};
    for (const LabelledMethod& a : approximations) {
      const AngleErrorStats& e = row.at_worst.vs_exact[method_index(a.method)];
      cells.insert(cells.end(), {degrees(e.p95_deg), degrees(e.max_deg), percent(e.over15)});
    }
  }
  return table;
}

// summary.json's "animations": [{"name", "index", "time" (the worst), "error_deg" (its
// area-weighted error), "poses" (what the search cost), "methods": {"<name>": S}}].
nlohmann::ordered_json animations_to_json(const Character& character,
                                          std::span<const AnimationWorstError> animations,
                                          std::span<const NormalMethod> methods) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const AnimationWorstError& row : animations) {
    nlohmann::ordered_json per_method = nlohmann::ordered_json::object();
    for (NormalMethod m : methods)
      if (m != NormalMethod::kExact)
        per_method[std::string(method_name(m))] =
            angle_stats_to_json(row.at_worst.vs_exact[method_index(m)]);
    list.push_back({{"name", animation_label(character, row.animation)},
                    {"index", row.animation},
                    {"time", row.worst.time},
                    {"error_deg", row.worst.error_deg},
                    {"poses", row.worst.poses},
                    {"methods", per_method}});
  }
  return list;
}

// A file name for a joint's thumbnail: its rank, then its name with anything but letters,
// digits, '-' and '_' as '_' (names come from the user's file), e.g. "close_up_1_LeftArm.png".
std::string thumbnail_file(std::size_t rank, const std::string& joint) {
  std::string name;
  for (char c : joint.substr(0, 48))
    name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return "close_up_" + std::to_string(rank + 1) + "_" + name + ".png";
}

// The page's first section: the summary in plain words, its figures as a table, and how the
// report was made.
ReportSection summary_section(const ReportSummary& summary, const Character& character,
                              SkinningModel skinning) {
  ReportSection section;
  section.heading = "Summary";
  section.paragraphs = summary_paragraphs(summary, character, skinning);
  ReportTable& table = section.tables.emplace_back();
  table.header = {"approximation",      "visible > 5 deg",   "visible > 15 deg",
                  "visible flipped",    "vertices > 5 deg",  "vertices > 15 deg",
                  "vertices p95 (deg)", "vertices max (deg)"};
  table.numeric.assign(table.header.size(), true);
  table.numeric[0] = false;
  for (const SummaryApproximation& a : summary.approximations)
    table.rows.push_back({a.label, percent(a.visible_share(a.visible.pixels_over_5)),
                          percent(a.visible_share(a.visible.pixels_over_15)),
                          percent(a.visible_share(a.visible.pixels_over_90)),
                          percent(a.vertices.over5), percent(a.vertices.over15),
                          degrees(a.vertices.p95_deg), degrees(a.vertices.max_deg)});
  section.facts = {{"command line", summary.command_line},
                   {"skinray", summary.version},
                   {"date (UTC)", summary.date}};
  return section;
}

ReportImage write_chart(const fs::path& folder, const std::string& file, Chart chart,
                        const std::string& caption) {
  const std::string svg =
      encode_charts(std::span(&chart, 1), ChartFormat::kSvg, kChartWidth, kChartHeight);
  write_file_atomically(folder / file, bytes_of(svg));
  return {file, caption, kChartWidth, kChartHeight};
}

// The short turntable: exact beside eq2 and its error, small, the animation played once while
// the camera turns. Frames go to a scratch folder inside the report's temporary folder and
// are removed once the GIF is made.
ReportImage write_turntable_gif(const EmbreeDevice& device, const ReportRequest& options,
                                const LoadedCharacter& loaded, const PreparedCharacter& prepared,
                                const fs::path& folder) {
  TurntableJob job;
  job.prepared = &prepared;
  job.animation = loaded.animation;
  job.skinning = loaded.skinning;
  job.settings = options.settings;
  job.settings.width = options.turntable_width, job.settings.height = options.turntable_height;
  job.settings.auto_size = false;  // --turntable-size: small and fixed
  job.settings.spp = std::min(job.settings.spp, 4);
  job.compare = true;
  const NormalMethod approximation = default_compared_methods(loaded.skinning).front();
  job.compared = {approximation};
  job.motion =
      turntable_motion(loaded, options.character.time.has_value(), options.turntable_frames,
                       options.settings.framing.azimuth_deg, 360.0f);
  job.title = loaded.label + ", animation " + loaded.animation_label;
  if (loaded.skinning != SkinningModel::kLinearBlend)
    job.title += ", " + std::string(skinning_description(loaded.skinning));
  job.folder = folder / "frames";
  for (int k = 0; k < options.turntable_frames; ++k) job.frames.push_back(k);
  std::error_code ec;
  if (!fs::create_directory(job.folder, ec) || ec)
    throw InputError(job.folder.string() + ": cannot create the frames folder: " + ec.message());
  render_turntable(device, job);
  std::vector<fs::path> frames;
  for (int k : job.frames) frames.push_back(frame_path(job.folder, k));
  write_gif(frames, folder / "turntable.gif", options.fps);
  fs::remove_all(job.folder);
  return {"turntable.gif", std::to_string(options.turntable_frames) + " frames: exact, " +
                               std::string(method_name(approximation)) + " and its error"};
}

}  // namespace

void write_report(const ReportRequest& options) {
  // Everything is checked before any work and before the folder is made.
  const SkinningModel skinning = options.character.skinning();
  const Reference& reference = options.reference;
  check_mapped_errors(options.settings, reference.method);
  const bool lbs = skinning == SkinningModel::kLinearBlend;
  const std::span<const NormalMethod> methods = skinning_methods(skinning);
  const std::vector<NormalMethod> compared = compared_methods(options.methods, skinning);
  const std::string ranked(method_name(compared.front()));
  // The still as `compare` makes it with the same options: by default close-ups of the worst
  // visible joint.
  const bool close_ups = options.focus != "none";
  const int error_panels = compare_error_panel_count(compared, reference.method);
  const int panels = compare_panel_count(compared, options.diff, close_ups, reference.method);
  AtomicFolder folder(options.output, is_earlier_report(options.output));
  const Study study({.character = options.character,
                     .reference = reference,
                     .settings = options.settings,
                     .panels = panels,
                     .error_panels = error_panels,
                     .max_memory_bytes = options.max_memory_bytes,
                     .stats = true,
                     .focus = options.focus,
                     .facing = options.facing,
                     .on_loaded = options.on_loaded});
  const LoadedCharacter& loaded = study.loaded();
  const Character& character = loaded.character;
  const PreparedCharacter& prepared = study.prepared();
  const PosedCharacter& posed = study.pose().posed;
  const CharacterErrorStats& stats = *study.pose().stats;
  const fs::path dir = folder.temp_path();

  ReportPage page;
  page.title = "skinray report: " + loaded.label;
  if (!lbs) page.title += " (" + std::string(skinning_description(skinning)) + ")";
  ReportSection& about = page.sections.emplace_back();
  about.heading = "Character";
  const std::string time_rule = time_rule_note(loaded.time_rule, loaded.skinning);
  about.facts = {{"model", loaded.label},
                 {"source", character.source},
                 {"animation", loaded.animation_label},
                 {"time shown", degrees(loaded.time) + " s" + time_rule},
                 {"skinning", std::string(skinning_name(skinning)) + " (" +
                                  std::string(skinning_description(skinning)) + ")"},
                 {"vertices", std::to_string(stats.vertices)},
                 {"parts", std::to_string(character.parts.size())},
                 {"joints", std::to_string(joint_count(character))},
                 {"error panels against", std::string(method_name(reference.method))},
                 {"rest normals",
                  reference.rest_normals == RestNormals::kLimit ? "limit surface" : "authored"}};
  const std::string morphs =
      morph_weights_text(morph_weights_at(character, loaded.animation, loaded.time));
  if (!morphs.empty()) about.facts.push_back({"morph weights", morphs});
  if (stats.has_morphs)
    about.facts.push_back(
        {"morph normal error",
         degrees(stats.morph_normal_error.mean_deg) + " mean, " +
             degrees(stats.morph_normal_error.max_deg) + " max degrees over " +
             std::to_string(stats.morph_normal_error.count) +
             " morphing vertices (the blended rest normal against the morphed surface's)"});
  if (stats.has_limit)
    about.facts.push_back(
        {"limit surface", "Loop (OpenSubdiv), " + std::to_string(stats.limit.crease_edges) +
                              " crease edges, " + std::to_string(stats.limit.excluded()) +
                              " vertices left out"});
  about.paragraphs = character.notes;
  const std::string missing_normals = study.missing_normals_note();
  if (!missing_normals.empty()) about.paragraphs.push_back(missing_normals.substr(3));

  const RenderSettings& settings = study.settings();
  // The report's still has always given the time to 2 decimals (Study::title() to 3).
  const std::string title = loaded.label + "   animation " + loaded.animation_label +
                            "   t = " + degrees(loaded.time) + " s" + time_rule + missing_normals +
                            skinning_title_note(skinning) + reference_note(reference);
  // The summary's approximations: the compared ones and the engine's method, one per group of
  // methods that give the same normals, each tallied over the still's visible surface.
  const MethodAgreement agreement = method_agreement(prepared, posed, methods);
  std::vector<NormalMethod> judged = compared;
  if (std::find(judged.begin(), judged.end(), engine_method(skinning)) == judged.end())
    judged.push_back(engine_method(skinning));
  const std::vector<LabelledMethod> approximations = one_per_group(judged, agreement.groups);
  std::vector<NormalMethod> visible_methods;
  for (const LabelledMethod& a : approximations) visible_methods.push_back(a.method);
  const CompareStill still =
      render_compare_still(*study.pose().scene, posed, study.view(), compared, title, settings,
                           {.diff = options.diff,
                            .focus = study.focus(),
                            .skinning = skinning,
                            .reference = reference.method,
                            .visible_methods = visible_methods});
  check_not_blank(still.hit_samples, character.source);
  write_file_atomically(dir / "compare.png", encode_image(still.layout.image, "compare.png"));
  write_file_atomically(dir / "compare.json",
                        bytes_of(compare_document(loaded, posed, stats, still, settings,
                                                  "compare.png", study.facing())
                                     .dump(2) +
                                 "\n"));
  std::string compared_names;  // "eq2, eq3 and blended"
  for (std::size_t i = 0; i < compared.size(); ++i)
    compared_names += (i == 0                     ? ""
                       : i + 1 == compared.size() ? " and "
                                                  : ", ") +
                      std::string(method_name(compared[i]));
  ReportSection& pictures = page.sections.emplace_back();
  pictures.heading = "Comparison still";
  pictures.paragraphs = {
      lbs ? "The exact normal (eq. 1 of Merry, Marais and Gain 2006) beside the approximations " +
                compared_names +
                ", shaded from the same ray hits, and the angle between each approximation "
                "and the exact normal per pixel, on one colour scale (the 99th percentile of the "
                "pixel "
                "errors, rounded up)."
          : "Dual quaternion skinning (Kavan et al. 2008): the exact normal (from the Jacobian of "
            "the whole DQS map, weight gradients included) beside rotation (the blended rotation, "
            "what engines do), shaded from the same ray hits, and the angle between them per "
            "pixel, on one colour scale (the 99th percentile of the pixel errors, rounded up)."};
  if (still.focus)
    pictures.paragraphs.push_back(
        "The second row renders the same panels again as close-ups of " + still.focus->joint +
        ", the joint whose vertices seen in the full view have the largest " + ranked +
        " error, from the same eye and with the same lights: the same highlights, larger. The "
        "full row marks the region.");
  pictures.images.push_back(
      {"compare.png", "comparison still", still.layout.image.width, still.layout.image.height});
  // The three best-ranked focus candidates' close-ups, small, each linked to its image.
  const double figure_pixels = double(still.hit_samples) / double(settings.spp);
  const std::vector<JointVisibleError> worst_regions =
      best_focus_candidates(still.candidates, figure_pixels, kThumbnails);
  nlohmann::ordered_json thumbnails = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < worst_regions.size(); ++k) {
    const std::string joint = joint_label(character, worst_regions[k].node);
    const CompareLayout thumbnail =
        close_up_thumbnail(*study.pose().scene, posed, study.view(), settings, worst_regions[k],
                           compared.front(), still.error_max_deg, kThumbnailPanelWidth, joint);
    const std::string file = thumbnail_file(k, joint);
    write_file_atomically(dir / file, encode_image(thumbnail.image, file));
    const ReportImage image = {
        file,
        std::to_string(k + 1) + ". " + joint + ": " + ranked + " visible error " +
            std::to_string(std::llround(worst_regions[k].visible_error)) + " deg px",
        thumbnail.image.width, thumbnail.image.height, file};
    pictures.images.push_back(image);
    thumbnails.push_back({{"joint", joint}, {"index", worst_regions[k].node}, {"file", file}});
  }
  if (!worst_regions.empty())
    pictures.paragraphs.push_back(
        "Below the still, the close-ups of the " + std::to_string(worst_regions.size()) +
        " joints that put the most " + ranked +
        " error on screen (each covering at least 0.5% of the figure), exact beside " + ranked +
        "'s error on the still's scale; each links to its image.");

  ReportSection& numbers = page.sections.emplace_back();
  numbers.heading = "Whole character";
  numbers.paragraphs = {
      "Angle between each method's vertex normals and the exact ones, and "
      "the posed mesh's own face-averaged normals (recomputed), in degrees."};
  if (stats.has_limit)
    numbers.paragraphs.push_back(
        "vs limit: against the normal of the posed Loop limit surface of the rest mesh (the skin "
        "weights subdivided with it): a smooth truth where the mesh is coarse. Vertices on "
        "creases, non-manifold or degenerate are left out.");
  if (!agreement.note.empty()) {
    std::string note = agreement.note;
    note[0] = char(std::toupper(static_cast<unsigned char>(note[0])));
    numbers.paragraphs.push_back(note + ".");
  }
  for (const auto& [method, regions] : agreement.flipped)
    numbers.paragraphs.push_back("Flipped normals: " + flipped_summary(character, method, regions) +
                                 ".");
  numbers.tables.push_back(whole_character_table(stats, methods, agreement.groups));

  const std::vector<JointErrorStats> joints =
      joint_error_stats(prepared, posed, methods, compared.front());
  ReportSection& per_joint = page.sections.emplace_back();
  per_joint.heading = "Where: the worst joints";
  per_joint.paragraphs = {
      "A joint's region is the vertices whose largest skin weight is on it. The " +
      std::to_string(std::min(kJointsShown, joints.size())) + " of " +
      std::to_string(joints.size()) + " joints that put the most of " + ranked +
      "'s error on screen in the still's full view (visible error: over the pixels where the "
      "joint is seen, the angle to the exact normal above 2 degrees, in degree-pixels; the "
      "still's close-up is the first of them that covers 0.5% of the figure), then those it "
      "does not see; then each joint's vertex statistics, degrees."};
  per_joint.tables.push_back(joint_table(joints, still.candidates, compared.front(), methods));

  ReportSection& distributions = page.sections.emplace_back();
  distributions.heading = "How much: error distributions";
  distributions.images.push_back(
      write_chart(dir, "errors_vs_exact.svg",
                  angle_cdf_chart(prepared, posed, methods, NormalMethod::kExact, agreement.groups),
                  "share of vertices under each angle to the exact normal"));
  distributions.images.push_back(write_chart(
      dir, "errors_vs_recomputed.svg",
      angle_cdf_chart(prepared, posed, methods, NormalMethod::kRecomputed, agreement.groups),
      "share of vertices under each angle to the posed mesh's own normals"));
  if (stats.has_limit)
    distributions.images.push_back(write_chart(
        dir, "errors_vs_limit.svg",
        angle_cdf_chart(prepared, posed, methods, NormalMethod::kLimit, agreement.groups),
        "share of vertices under each angle to the posed limit surface's normals"));

  std::vector<TimeErrorStats> over_time;
  if (loaded.animation >= 0) {
    over_time = error_over_time(prepared, loaded.animation, kOverTimeSamples, methods, tbb_ranges(),
                                skinning);
    // recomputed is left out here: at hard edges it is far from exact at every time, and its
    // curve would flatten the others (lbs: eq2, eq3, blended; dqs: rotation).
    std::vector<NormalMethod> over_time_methods;
    for (NormalMethod m : methods)
      if (m != NormalMethod::kExact && m != NormalMethod::kRecomputed)
        over_time_methods.push_back(m);
    ReportSection& when = page.sections.emplace_back();
    when.heading = "When: over the animation";
    const std::string samples =
        std::to_string(kOverTimeSamples) + " times over animation " + loaded.animation_label;
    when.images.push_back(write_chart(
        dir, "errors_over_time.svg",
        over_time_chart(over_time, over_time_methods, OverTimeMeasure::kP95), "p95, " + samples));
    when.images.push_back(write_chart(
        dir, "errors_over_time_p99.svg",
        over_time_chart(over_time, over_time_methods, OverTimeMeasure::kP99), "p99, " + samples));
    when.images.push_back(write_chart(
        dir, "errors_over_time_max.svg",
        over_time_chart(over_time, over_time_methods, OverTimeMeasure::kMax), "max, " + samples));
    when.images.push_back(
        write_chart(dir, "errors_over_time_over15.svg",
                    over_time_chart(over_time, over_time_methods, OverTimeMeasure::kOver15),
                    "share of vertices over 15 degrees, " + samples));
  }

  // Every clip of the file at its own worst time, searched as --time worst searches.
  const std::vector<AnimationWorstError> animations = animation_worst_errors(
      prepared, first_approximation(skinning), methods, skinning, tbb_ranges());
  if (!animations.empty()) {
    ReportSection& clips = page.sections.emplace_back();
    clips.heading = "Every animation at its worst";
    const WorstTimeSearch& search = animations.front().search;
    clips.paragraphs = {
        "Each animation of the file at its own worst time: the time of the largest area-weighted "
        "angle of " +
        std::string(method_name(first_approximation(skinning))) +
        " to exact (the rule of --time worst), searched over " + std::to_string(search.samples) +
        " evenly spaced times and " + std::to_string(search.refine_rounds) + " rounds of " +
        std::to_string(search.refine_samples) +
        " around the best; then every approximation's angle to exact over all vertices there, "
        "in degrees, and the share of vertices above 15 degrees."};
    clips.tables.push_back(animations_table(character, animations, approximations));
  }

  if (options.turntable_frames > 0) {
    ReportSection& turntable = page.sections.emplace_back();
    turntable.heading = "Turntable";
    turntable.images.push_back(write_turntable_gif(study.device(), options, loaded, prepared, dir));
  }

  write_file_atomically(dir / "stats.json",
                        bytes_of(stats_document(options.character, loaded, prepared, posed, stats,
                                                joints, over_time, agreement)
                                     .dump(2) +
                                 "\n"));
  ReportSummary summary = report_summary(loaded, still, stats, agreement, approximations);
  summary.command_line = options.command_line;
  summary.version = options.version;
  summary.date = utc_now_iso8601();
  nlohmann::ordered_json summary_doc = {
      {"summary", summary_to_json(summary, character)},
      {"animations", animations_to_json(character, animations, methods)},
      {"close_ups", thumbnails}};
  write_file_atomically(dir / "summary.json", bytes_of(summary_doc.dump(2) + "\n"));
  page.sections.insert(page.sections.begin(), summary_section(summary, character, skinning));

  ReportSection& data = page.sections.emplace_back();
  data.heading = "Data";
  data.links = {
      {"summary.json",
       "the summary's figures, every animation at its worst time and the close-ups (JSON)"},
      {"stats.json", "statistics (JSON, as skinray stats --json --by-joint --over-time 32" +
                         std::string(lbs ? "" : " --skinning dqs") + reference_flags(reference) +
                         ")"},
      {"compare.json", "the comparison still's statistics (JSON, as skinray compare writes)"}};

  write_file_atomically(dir / "index.html", bytes_of(report_html(page)));
  folder.commit();
}

}  // namespace skinray
