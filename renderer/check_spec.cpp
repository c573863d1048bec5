#include "renderer/check_spec.h"

#include "renderer/facing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "renderer/study_options.h"
#include "scenes/builtin_characters.h"
#include "scenes/gltf_files.h"
#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"

namespace skinray {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Where an error is: "SPEC.json: case 'arm': ".
struct Place {
  std::string prefix;
  [[noreturn]] void fail(const std::string& what) const { throw InputError(prefix + what); }
};

double number(const json& value, const std::string& key, const Place& at, double lo, double hi) {
  if (!value.is_number()) at.fail(key + ": expected a number, got " + value.dump());
  const double x = value.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    at.fail(key + ": " + value.dump() + " is outside " + json(lo).dump() + " .. " +
            json(hi).dump());
  return x;
}

std::string text(const json& value, const std::string& key, const Place& at) {
  if (!value.is_string()) at.fail(key + ": expected a string, got " + value.dump());
  return value.get<std::string>();
}

bool boolean(const json& value, const std::string& key, const Place& at) {
  if (!value.is_boolean()) at.fail(key + ": expected true or false, got " + value.dump());
  return value.get<bool>();
}

int integer(const json& value, const std::string& key, const Place& at, int lo, int hi) {
  if (!value.is_number_integer()) at.fail(key + ": expected a whole number, got " + value.dump());
  // Compared in the JSON number's own type: 2^64 - 1 must not read as -1.
  const bool in_range = value.is_number_unsigned()
                            ? value.get<uint64_t>() <= uint64_t(std::max(hi, 0)) &&
                                  int64_t(value.get<uint64_t>()) >= lo
                            : value.get<int64_t>() >= lo && value.get<int64_t>() <= hi;
  if (!in_range)
    at.fail(key + ": " + value.dump() + " is outside " + std::to_string(lo) + " .. " +
            std::to_string(hi));
  return int(value.get<long long>());
}

const double kInf = HUGE_VAL;

// `path` lies in `folder` or below, once both are canonical (links resolved, "." and ".."
// folded), so that no SPEC key reads or writes elsewhere unless the user allows it.
bool lies_inside(const fs::path& path, const fs::path& folder) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  const fs::path f = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  return !ec && gltf::is_inside(p, f);
}

// at.fail naming `key` unless `path` lies inside `folder` (or the user allowed any path).
void confine(const fs::path& path, const fs::path& folder, const std::string& key, const Place& at,
             bool allow_outside) {
  if (!allow_outside && !lies_inside(path, folder))
    at.fail(key + ": " + path.string() + " is outside " + folder.string() +
            " (--allow-outside-paths permits it)");
}

// Where a SPEC's keys may point: models inside `models` (model_folder, --models or the SPEC's
// folder) unless `allow_outside`.
struct SpecFolders {
  fs::path models;
  bool allow_outside = false;
};

// Applies one case key to `c`.
void apply(CheckCase& c, const std::string& key, const json& v, const SpecFolders& folders,
           const Place& at) {
  RenderSettings& s = c.settings;
  if (key == "model") {
    const fs::path model = folders.models / text(v, key, at);
    confine(model, folders.models, key, at, folders.allow_outside);
    std::error_code ec;
    if (!fs::is_regular_file(model, ec)) at.fail("model: " + model.string() + " does not exist");
    c.character.model = model.string();
  } else if (key == "scene") {
    c.character.scene = text(v, key, at);
    const std::vector<std::string> names = builtin_character_names();
    if (std::find(names.begin(), names.end(), c.character.scene) == names.end()) {
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
      at.fail("scene: '" + c.character.scene + "' is not a built-in (" + known + ")");
    }
  } else if (key == "bumps") {
    c.character.bumps = boolean(v, key, at);
  } else if (key == "normal_maps") {
    s.shading.normal_maps = boolean(v, key, at);
  } else if (key == "normal_map_transform") {
    const std::string transform = text(v, key, at);
    try {
      s.shading.normal_map_transform = parse_normal_map_transform(transform);
    } catch (const InputError& e) {
      at.fail(std::string("normal_map_transform: ") + e.what());
    }
  } else if (key == "mapped") {
    s.mapped_errors = boolean(v, key, at);
  } else if (key == "animation") {
    c.character.anim =
        v.is_number_integer() ? std::to_string(integer(v, key, at, 0, 1 << 20)) : text(v, key, at);
  } else if (key == "time") {
    if (v.is_string()) {
      try {
        parse_time(v.get<std::string>(), c.character, "time");
      } catch (const InputError& e) {
        at.fail(e.what());
      }
    } else {
      c.character.time = number(v, key, at, -1e9, 1e9);
    }
  } else if (key == "morph") {
    // {"NAME": W, ...}: as --morph NAME=W for each.
    if (!v.is_object()) at.fail("morph: expected an object of target names and weights");
    c.character.morphs.clear();
    for (const auto& [target, weight] : v.items())
      c.character.morphs.push_back(
          {target, float(number(weight, "morph." + target, at, -1e6, 1e6))});
  } else if (key == "smooth_missing_normals") {
    c.character.smooth_missing_normals = boolean(v, key, at);
  } else if (key == "skinning") {
    try {
      if (v.is_array()) {
        std::vector<std::string> names;
        for (const json& m : v) names.push_back(text(m, key, at));
        c.skinnings = skinning_models(names, "skinning " + v.dump(), /*several=*/true);
      } else {
        c.skinnings = parse_skinning_list(text(v, key, at), "skinning " + v.dump(), true);
      }
    } catch (const InputError& e) {
      at.fail(e.what());
    }
  } else if (key == "method") {
    c.method_key = text(v, key, at);
    if (!parse_method(c.method_key))
      method_for_skinning(c.method_key, "method");  // names the choices
  } else if (key == "view") {
    const std::string view = text(v, key, at);
    if (view == "shaded")
      c.view = CheckCase::View::kShaded;
    else if (view == "error")
      c.view = CheckCase::View::kError;
    else if (view == "compare")
      c.view = CheckCase::View::kCompare;
    else
      at.fail("view: '" + view + "': expected shaded, error or compare");
  } else if (key == "methods") {
    if (!v.is_array()) at.fail("methods: expected a list of method names");
    c.methods_key.clear();
    for (const json& m : v) c.methods_key.push_back(text(m, key, at));
    for (const std::string& name : c.methods_key)
      if (!parse_method(name)) method_for_skinning(name, "methods");  // names the choices
    c.methods_given = true;
  } else if (key == "title") {
    c.title = text(v, key, at);
  } else if (key == "size") {
    try {
      parse_size(text(v, key, at), s.width, s.height);
    } catch (const InputError& e) {
      at.fail(std::string("size: ") + e.what());
    }
  } else if (key == "spp") {
    s.spp = integer(v, key, at, 1, 4096);
  } else if (key == "azimuth") {
    s.framing.azimuth_deg = float(number(v, key, at, -1e6, 1e6));
    c.facing.clear();  // the azimuth as given, as --azimuth
  } else if (key == "facing") {
    c.facing = text(v, key, at);
    try {
      parse_facing(c.facing, "facing");
    } catch (const InputError& e) {
      at.fail(e.what());
    }
  } else if (key == "elevation") {
    s.framing.elevation_deg = float(number(v, key, at, -89.0, 89.0));
  } else if (key == "fov") {
    s.framing.vertical_fov_deg = float(number(v, key, at, 1.0, 170.0));
  } else if (key == "key") {
    s.lights.key = float(number(v, key, at, 0.0, 1e6));
  } else if (key == "fill") {
    s.lights.fill = float(number(v, key, at, 0.0, 1e6));
  } else if (key == "rim") {
    s.lights.rim = float(number(v, key, at, 0.0, 1e6));
  } else if (key == "shadows") {
    s.shading.shadows = boolean(v, key, at);
  } else if (key == "ambient") {
    s.shading.ambient = float(number(v, key, at, 0.0, 10.0));
  } else if (key == "diffuse") {
    s.shading.diffuse = float(number(v, key, at, 0.0, 10.0));
  } else if (key == "specular") {
    s.shading.specular = float(number(v, key, at, 0.0, 10.0));
  } else if (key == "shininess") {
    s.shading.shininess = float(number(v, key, at, 0.0, 10000.0));
  } else if (key == "material") {
    try {
      s.shading.material = parse_material_model(text(v, key, at));
    } catch (const InputError& e) {
      at.fail(std::string("material: ") + e.what());
    }
    c.character.metallic_roughness_textures = s.shading.material == MaterialModel::kGltf;
  } else if (key == "tone") {
    try {
      s.shading.tone = parse_tone_curve(text(v, key, at));
    } catch (const InputError& e) {
      at.fail(std::string("tone: ") + e.what());
    }
  } else if (key == "exposure") {
    s.shading.exposure = float(number(v, key, at, 1e-3, 1e3));
  } else if (key == "background") {
    if (!v.is_array() || v.size() != 3) at.fail("background: expected [r, g, b] (linear, 0..1)");
    for (int i = 0; i < 3; ++i) s.shading.background[i] = float(number(v[i], key, at, 0.0, 1e3));
  } else if (key == "error_max") {
    s.auto_error_max = v.is_string() && v.get<std::string>() == "auto";
    if (!s.auto_error_max) s.error_max_deg = float(number(v, key, at, 0.1, 180.0));
  } else if (key == "focus") {
    c.focus = text(v, key, at);
  } else if (key == "reference") {
    c.reference_key.reference = text(v, key, at);
  } else if (key == "rest_normals") {
    c.reference_key.rest_normals = text(v, key, at);
  } else if (key == "limit_creases") {
    c.reference_key.no_limit_creases = !boolean(v, key, at);
  } else if (key == "diff") {
    c.diff = boolean(v, key, at);
  } else if (key == "fail") {
    c.thresholds.fail = number(v, key, at, 0.0, kInf);
  } else if (key == "failpercent") {
    c.thresholds.failpercent = number(v, key, at, 0.0, 100.0);
  } else if (key == "hardfail") {
    c.thresholds.hardfail = number(v, key, at, 0.0, kInf);
  } else if (key == "meanfail") {
    c.thresholds.meanfail = number(v, key, at, 0.0, kInf);
  } else {
    at.fail("unknown key '" + key + "'");
  }
}

void apply_all(CheckCase& c, const json& keys, const SpecFolders& folders, const Place& at,
               const std::set<std::string>& reserved) {
  if (!keys.is_object()) at.fail("expected an object of keys, got " + keys.dump());
  if (keys.contains("facing") && keys.contains("azimuth"))
    at.fail("facing and azimuth: give one (azimuth replaces the facing rule)");
  for (const auto& [key, value] : keys.items()) {
    if (reserved.count(key)) continue;
    try {
      apply(c, key, value, folders, at);
    } catch (
        const InputError& e) {  // method_for_skinning and compared_methods do not know the case
      if (std::string_view(e.what()).starts_with(at.prefix)) throw;
      at.fail(e.what());
    }
  }
}

}  // namespace

// The case's methods checked against its skinning, once all its keys are read.
void resolve_methods(CheckCase& c, const Place& at) {
  const bool compare = c.view == CheckCase::View::kCompare;
  if (c.skinnings.size() > 1 && !compare)
    at.fail("skinning: a list of models goes with \"view\": \"compare\"");
  try {
    if (c.skinnings.size() > 1) {
      if (c.methods_given || c.diff || (c.focus != "none" && c.focus != "auto"))
        at.fail(
            "methods, diff and a focus joint do not go with several skinning models (each row "
            "shows the model's exact and its engine method, with no close-up row)");
      const ReferenceOptions defaults;
      if (c.reference_key.reference != defaults.reference ||
          !c.reference_key.rest_normals.empty() || c.reference_key.no_limit_creases)
        at.fail(
            "reference, rest_normals and limit_creases take one skinning model (each row is "
            "measured against its own exact normal)");
      c.compared.clear();
      return;
    }
    const SkinningModel skinning = c.skinnings.front();
    c.reference = parse_reference(c.reference_key);
    check_mapped_errors(c.settings, c.reference.method);
    c.method = method_for_skinning(c.method_key, "method", skinning);
    if (compare) c.compared = compared_methods(c.methods_key, skinning);
  } catch (const InputError& e) {
    if (std::string_view(e.what()).starts_with(at.prefix)) throw;
    at.fail(e.what());
  }
}

CheckSpec read_check_spec(const fs::path& file, const std::optional<fs::path>& model_folder,
                          SkinningModel skinning, const CheckSpecLimits& limits) {
  const Place top{file.string() + ": "};
  // A regular file of bounded size (not /dev/zero, not a FIFO that never ends).
  const std::vector<uint8_t> bytes = gltf::read_regular_file(file, limits.max_spec_bytes + 1);
  if (bytes.size() > limits.max_spec_bytes)
    top.fail("the SPEC is larger than " + std::to_string(limits.max_spec_bytes >> 20) +
             " MB (--max-spec-mb)");
  json doc;
  try {
    doc = json::parse(bytes.begin(), bytes.end());
  } catch (const json::parse_error& e) {
    // Where, not what: the bytes of a file that is not JSON are not echoed.
    top.fail("not JSON: syntax error at byte " + std::to_string(e.byte));
  }
  if (!doc.is_object()) top.fail("expected an object with \"cases\"");
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  fs::path expected_folder = folder;
  fs::path models = folder;
  for (const auto& [key, value] : doc.items()) {
    if (key == "expected_folder")
      expected_folder = folder / text(value, key, top);
    else if (key == "model_folder")
      models = folder / text(value, key, top);
    else if (key != "cases" && key != "defaults")
      top.fail("unknown key '" + key + "' (expected_folder, model_folder, defaults, cases)");
  }
  if (model_folder) models = *model_folder;
  confine(expected_folder, folder, "expected_folder", top, limits.allow_outside_paths);
  const SpecFolders folder_of_models{models, limits.allow_outside_paths};
  CheckCase defaults;
  defaults.skinnings = {skinning};
  if (doc.contains("defaults"))
    apply_all(defaults, doc["defaults"], folder_of_models, Place{file.string() + ": defaults: "},
              {});
  if (!doc.contains("cases") || !doc["cases"].is_array() || doc["cases"].empty())
    top.fail("\"cases\": expected a non-empty list of cases");
  CheckSpec spec{.file = file, .cases = {}};
  std::set<std::string> names;
  for (std::size_t i = 0; i < doc["cases"].size(); ++i) {
    const json& item = doc["cases"][i];
    const Place numbered{file.string() + ": case " + std::to_string(i + 1) + ": "};
    if (!item.is_object() || !item.contains("name") || !item["name"].is_string() ||
        item["name"].get<std::string>().empty())
      numbered.fail("expected an object with a \"name\" string");
    CheckCase c = defaults;
    c.name = item["name"].get<std::string>();
    const Place at{file.string() + ": case '" + c.name + "': "};
    if (item.contains("model") && item.contains("scene")) at.fail("give model or scene, not both");
    if (item.contains("model")) c.character.scene.clear();
    if (item.contains("scene")) c.character.model.clear();
    // "times": one case per time, NAME_tT (T as %g), each with its own expected NAME_tT.png.
    std::vector<double> times;
    if (item.contains("times")) {
      if (item.contains("time") || item.contains("expected"))
        at.fail("times: give times, or time (and expected), not both");
      const json& list = item["times"];
      if (!list.is_array() || list.empty()) at.fail("times: expected a list of seconds");
      for (const json& t : list) times.push_back(number(t, "times", at, -1e9, 1e9));
    }
    // The name becomes file names in --out and the expected folder: one plain file name.
    if (c.name == "." || c.name == ".." || c.name.front() == '.' ||
        c.name.find_first_of("/\\") != std::string::npos || printable(c.name) != c.name)
      at.fail("name: use a plain file name (no '/', no leading '.', no control characters)");
    apply_all(c, item, folder_of_models, at, {"name", "expected", "times"});
    if (c.view != CheckCase::View::kCompare && (c.focus != "none" || c.diff))
      at.fail("focus and diff go with \"view\": \"compare\"");
    resolve_methods(c, at);
    if (times.empty()) {
      if (!names.insert(c.name).second) at.fail("a second case of this name");
      c.expected =
          expected_folder /
          (item.contains("expected") ? text(item["expected"], "expected", at) : c.name + ".png");
      confine(c.expected, folder, "expected", at, limits.allow_outside_paths);
      spec.cases.push_back(std::move(c));
      continue;
    }
    for (double t : times) {
      CheckCase at_time = c;
      char suffix[40];
      std::snprintf(suffix, sizeof suffix, "_t%g", t);
      at_time.name = c.name + suffix;
      at_time.character.time = t;
      if (!names.insert(at_time.name).second)
        at.fail("times: a second case named '" + at_time.name + "'");
      at_time.expected = expected_folder / (at_time.name + ".png");
      confine(at_time.expected, folder, "times", at, limits.allow_outside_paths);
      spec.cases.push_back(std::move(at_time));
    }
  }
  return spec;
}

}  // namespace skinray
