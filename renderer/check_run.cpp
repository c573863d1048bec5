#include "renderer/check_run.h"

#include "renderer/facing.h"

#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <tuple>

#include "renderer/figures/compare_still.h"
#include "renderer/images/image_library.h"
#include "renderer/images/image_output.h"
#include "renderer/study.h"
#include "renderer/study_options.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "skinning/base/timer.h"
#include "skinning/posing.h"

namespace skinray {

namespace fs = std::filesystem;

namespace {

// Cases with equal keys pose the same character the same way.
// (Normal maps on or off decide whether tangents are posed.)
std::tuple<std::string, std::string, std::string, std::optional<double>, TimeRule, int, bool, bool,
           bool, std::vector<SkinningModel>, NormalMethod, RestNormals, bool,
           std::vector<std::pair<std::string, float>>>
pose_key(const CheckCase& c) {
  const CharacterRequest& o = c.character;
  std::vector<std::pair<std::string, float>> morphs;
  for (const MorphSetting& m : o.morphs) morphs.emplace_back(m.target, m.weight);
  return {o.model,
          o.scene,
          o.anim,
          o.time,
          o.time_rule,
          o.resolution,
          o.bumps,
          c.settings.shading.normal_maps,
          o.smooth_missing_normals,
          c.skinnings,
          c.reference.method,
          c.reference.rest_normals,
          c.reference.limit.hard_edge_creases,
          morphs};
}

bool same_render(const RenderSettings& a, const RenderSettings& b) {
  const auto key = [](const RenderSettings& s) {
    return std::tuple(s.width, s.height, s.spp, s.framing.azimuth_deg, s.framing.elevation_deg,
                      s.framing.vertical_fov_deg, s.framing.margin, s.lights.key, s.lights.fill,
                      s.lights.rim, s.shading.ambient, s.shading.diffuse, s.shading.specular,
                      s.shading.shininess, s.shading.shadows, s.shading.background.x,
                      s.shading.background.y, s.shading.background.z, s.error_max_deg,
                      s.auto_error_max, s.shading.normal_maps, s.shading.normal_map_transform,
                      s.mapped_errors);
  };
  return key(a) == key(b);
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at))
    text.replace(at, from.size(), to), at += to.size();
  return text;
}

std::string compare_title(const CheckCase& c, const LoadedCharacter& loaded) {
  char time[32];
  std::snprintf(time, sizeof time, "%.3f", loaded.time);
  std::string title = replace_all(c.title, "{model}", loaded.label);
  title = replace_all(title, "{animation}", loaded.animation_label);
  title = replace_all(title, "{time}", time);
  std::string models;
  for (SkinningModel m : c.skinnings)
    models += (models.empty() ? "" : ", ") + std::string(skinning_description(m));
  if (title.find("{skinning}") != std::string::npos)
    return replace_all(title, "{skinning}", models);
  // Linear blend skinning alone is what glTF says: its titles stay as they were. Several
  // models: each row's heading names its own.
  return c.skinnings.size() == 1 ? title + skinning_title_note(c.skinnings.front()) : title;
}

// The study of the cases that pose alike (pose_key): their character, reference and poses, one
// per skinning model of the first case. The output's memory is checked per case, before any
// case renders (run_check).
StudyRequest group_request(const CheckCase& first) {
  StudyRequest request;
  request.character = first.character;
  request.character.skinnings = first.skinnings;
  request.reference = first.reference;
  request.settings = first.settings;  // the shading the poses are made for (normal maps)
  request.panels = 0;
  return request;
}

// A compare case of several skinning models: one row per model, one camera framed on every pose
// (as `compare --skinning lbs,dqs`).
Image render_skinnings_case(const CheckCase& c, const Study& study) {
  std::vector<SkinningRowInput> rows;
  Bounds bounds;
  for (const StudyPose& pose : study.poses()) {
    rows.push_back({pose.skinning, pose.scene.get(), &pose.posed});
    bounds.extend(pose.posed.bounds);
  }
  RenderSettings settings = c.settings;
  if (!c.facing.empty()) {  // as compare --skinning lbs,dqs: surveyed on the first model's pose
    const StudyPose& first = study.poses().front();
    settings.framing.azimuth_deg =
        choose_facing(parse_facing(c.facing, "facing"), study.loaded(), *first.scene, first.posed,
                      bounds, c.settings, first.skinning)
            .azimuth_deg;
  }
  const FrameView view = make_frame_view(bounds, settings);
  SkinningCompareStill still =
      render_skinning_compare_still(rows, view, compare_title(c, study.loaded()), settings);
  check_not_blank(still.hit_samples, study.loaded().character.source);
  return std::move(still.layout.image);
}

// The images of the cases `indices` (all posing alike), in that order.
std::vector<Image> render_group(const CheckSpec& spec, const std::vector<std::size_t>& indices) {
  const CheckCase& first = spec.cases[indices.front()];
  const Study study(group_request(first));
  std::vector<Image> images(indices.size());
  if (first.skinnings.size() > 1) {  // compare cases only (read_check_spec)
    for (std::size_t i = 0; i < indices.size(); ++i)
      images[i] = render_skinnings_case(spec.cases[indices[i]], study);
    return images;
  }
  const SkinningModel skinning = first.skinnings.front();
  const PosedCharacter& posed = study.pose().posed;
  const RayScene& scene = *study.pose().scene;
  // Each case's settings with the azimuth its facing rule chooses, as the commands choose it.
  std::vector<RenderSettings> settings(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const CheckCase& c = spec.cases[indices[i]];
    settings[i] = c.settings;
    if (c.facing.empty()) continue;
    settings[i].framing.azimuth_deg =
        choose_facing(parse_facing(c.facing, "facing"), study.loaded(), scene, posed, posed.bounds,
                      c.settings, skinning)
            .azimuth_deg;
  }
  std::vector<bool> done(indices.size(), false);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (done[i]) continue;
    const CheckCase& c = spec.cases[indices[i]];
    const FrameView view = make_frame_view(posed, settings[i]);
    if (c.view == CheckCase::View::kCompare) {
      const CompareStillOptions options{.diff = c.diff,
                                        .focus = focus_request(c.focus, study.prepared(), "focus"),
                                        .skinning = skinning,
                                        .reference = first.reference.method};
      CompareStill still = render_compare_still(
          scene, posed, view, c.compared, compare_title(c, study.loaded()), settings[i], options);
      check_not_blank(still.hit_samples, study.loaded().character.source);
      images[i] = std::move(still.layout.image);
      done[i] = true;
      continue;
    }
    // Every later shaded or error case with the same settings is shaded from the same trace; but
    // an automatic error scale is one case's own (as `render --view error` makes it), so such a
    // trace takes one error case at most.
    std::vector<std::size_t> members;
    std::vector<PanelSpec> panels;
    bool has_error = false;
    for (std::size_t j = i; j < indices.size(); ++j) {
      const CheckCase& other = spec.cases[indices[j]];
      if (done[j] || other.view == CheckCase::View::kCompare ||
          !same_render(settings[j], settings[i]))
        continue;
      const bool error = other.view == CheckCase::View::kError;
      if (error && has_error && other.settings.auto_error_max) continue;
      has_error = has_error || error;
      members.push_back(j);
      panels.push_back({other.view == CheckCase::View::kError ? PanelSpec::Kind::kError
                                                              : PanelSpec::Kind::kShaded,
                        other.method, first.reference.method});
    }
    RenderedPanels rendered = render_panels(scene, posed, view, settings[i], panels);
    check_not_blank(rendered.hit_samples, scene.prepared().character->source);
    for (std::size_t k = 0; k < members.size(); ++k) {
      images[members[k]] = std::move(rendered.panels[k].image);
      done[members[k]] = true;
    }
  }
  return images;
}

// The files a failed case leaves in --out; those of an earlier run are removed when it passes.
struct CaseOutputs {
  fs::path render, difference, side_by_side;
  CaseOutputs(const fs::path& out, const std::string& name)
      : render(out / (name + ".png")),
        difference(out / (name + ".diff.png")),
        side_by_side(out / (name + ".side_by_side.png")) {}
  void remove() const {
    std::error_code ec;
    for (const fs::path& p : {render, difference, side_by_side}) fs::remove(p, ec);
  }
};

// A case's result with its name and skinning models, not yet passed.
CaseResult named_result(const CheckCase& c) {
  CaseResult result;
  result.name = c.name;
  for (SkinningModel m : c.skinnings) {
    if (!result.skinning.empty()) result.skinning += ',';
    result.skinning += skinning_name(m);
  }
  return result;
}

CaseResult check_case(const CheckCase& c, const Image& image, const CheckOptions& options) {
  CaseResult result = named_result(c);
  const CaseOutputs outputs(options.out, c.name);
  const StoredImage render = srgb8_values(image);
  std::error_code ec;
  const bool have_expected = fs::is_regular_file(c.expected, ec);
  if (have_expected) {
    // Its size from the header first; decoded only when it matches, within the memory limit.
    const StoredImage expected =
        read_expected_image(c.expected, render, memory_limit_bytes(options.max_memory_bytes));
    result.comparison = compare_images(render, expected, c.thresholds);
    result.passed = result.comparison.passed;
    result.message = result.comparison.summary(c.thresholds);
    if (!result.passed && !options.update && result.comparison.problem.empty()) {
      fs::create_directories(options.out, ec);
      write_image(image, outputs.render);
      write_amplified_difference(render, expected, options.difference_scale, outputs.difference);
      write_side_by_side(render, expected, options.difference_scale, outputs.side_by_side);
      char scale[16];
      std::snprintf(scale, sizeof scale, "%g", options.difference_scale);
      result.message += "; render " + outputs.render.string() + ", difference (x" + scale + ") " +
                        outputs.difference.string() + ", expected | render | difference " +
                        outputs.side_by_side.string();
    }
  } else {
    result.message = "expected image " + c.expected.string() + " is missing";
  }
  if (options.update && !result.passed) {
    fs::create_directories(c.expected.parent_path(), ec);
    write_image(image, c.expected);
    result.updated = result.passed = true;
    result.message = "updated " + c.expected.string() + " (" + result.message + ")";
  } else if (!result.passed && !have_expected) {
    fs::create_directories(options.out, ec);
    write_image(image, outputs.render);
    result.message += "; render " + outputs.render.string() + " (--update makes it the expected)";
  }
  if (result.passed) outputs.remove();
  return result;
}

}  // namespace

std::vector<CaseResult> run_check(const CheckSpec& spec, const CheckOptions& options) {
  preload_image_library();  // OpenImageIO loads while the characters load and render
  // Each case's images fit in memory, before anything is loaded.
  for (const CheckCase& c : spec.cases) {
    const bool compare = c.view == CheckCase::View::kCompare;
    if (c.skinnings.size() > 1) {
      const int rows = int(c.skinnings.size());
      check_output_memory(c.settings, skinning_compare_panel_count(rows), rows,
                          options.max_memory_bytes);
      continue;
    }
    check_output_memory(
        c.settings,
        compare ? compare_panel_count(c.compared, c.diff, c.focus != "none", c.reference.method)
                : 1,
        compare ? compare_error_panel_count(c.compared, c.reference.method)
        : c.view == CheckCase::View::kError ? 1
                                            : 0,
        options.max_memory_bytes);
  }
  // Groups in the order of their first case, so that a character is loaded once.
  std::vector<std::vector<std::size_t>> groups;
  std::map<decltype(pose_key(spec.cases[0])), std::size_t> group_of;
  for (std::size_t i = 0; i < spec.cases.size(); ++i) {
    const auto [it, added] = group_of.emplace(pose_key(spec.cases[i]), groups.size());
    if (added) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  // What a case names that only its character can tell (the model's contents, the animation,
  // the time, a focus joint) is checked for every group before any case renders or writes.
  std::set<std::string> reported;  // characters whose load the caller has seen (on_loaded)
  for (const std::vector<std::size_t>& group : groups) {
    const auto in_case = [&](const CheckCase& c, const InputError& e) {
      return InputError(spec.file.string() + ": case '" + c.name + "': " + e.what(), e.rule());
    };
    const CheckCase& first = spec.cases[group.front()];
    std::optional<LoadedCharacter> loaded;
    std::optional<PreparedCharacter> prepared;
    try {
      loaded.emplace(load_character(first.character));
      // Groups differ by time, skinning or reference too: each character is reported once.
      if (options.on_loaded &&
          reported.insert(loaded->character.source + '\n' + loaded->label).second)
        options.on_loaded(*loaded);
      prepared.emplace(prepare_for_reference(*loaded, first.reference));
    } catch (const InputError& e) {
      throw in_case(first, e);
    }
    for (std::size_t i : group) try {
        focus_request(spec.cases[i].focus, *prepared, "focus");
      } catch (const InputError& e) {
        throw in_case(spec.cases[i], e);
      }
  }
  std::vector<CaseResult> results(spec.cases.size());
  for (const std::vector<std::size_t>& group : groups) {
    const Timer timer;
    std::vector<Image> images;
    std::string failure;
    try {
      images = render_group(spec, group);
    } catch (const InputError& e) {
      failure = e.what();  // this character's cases fail; the others still run
    }
    const double render_share = timer.seconds() / double(group.size());
    for (std::size_t k = 0; k < group.size(); ++k) {
      const CheckCase& c = spec.cases[group[k]];
      CaseResult& result = results[group[k]];
      const Timer compare_timer;
      if (failure.empty()) {
        result = check_case(c, images[k], options);
      } else {
        result = named_result(c);
        result.message = "cannot render: " + failure;
      }
      result.seconds = render_share + compare_timer.seconds();
      if (options.on_case) options.on_case(result);
    }
  }
  return results;
}

}  // namespace skinray
