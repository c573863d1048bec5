// The SPEC file of `skinray check`: regression cases for a user's characters, each a render
// (character, pose, method, view, camera, lights) and the expected image it is compared with
// (renderer/images/image_compare.h thresholds). Read and validated whole before anything is
// rendered.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "renderer/images/image_compare.h"
#include "renderer/tracing/render_settings.h"
#include "scenes/character_request.h"
#include "scenes/reference.h"
#include "skinning/normal_methods.h"

namespace skinray {

struct CheckCase {
  std::string name;
  CharacterRequest character;  // model: resolved against the SPEC's folder
  enum class View { kShaded, kError, kCompare } view = View::kShaded;
  // How the character is posed: one model; compare may give several (one row per model:
  // render_skinning_compare_still).
  std::vector<SkinningModel> skinnings = {SkinningModel::kLinearBlend};
  NormalMethod method = NormalMethod::kExact;  // shaded, error (against the reference); the model's
  // What error views measure against, the rest normals and the limit's creases (the options
  // --reference, --rest-normals, --no-limit-creases; one skinning model only).
  ReferenceOptions reference_key;
  Reference reference;
  std::vector<NormalMethod> compared;  // compare: exact against these
  // compare: the close-up row ("auto", "none" or a joint name) and the difference panels.
  std::string focus = "none";
  bool diff = false;
  // Where the case is seen from (renderer/facing.h: auto, front, back, left, right), as the
  // commands' --facing; empty when an "azimuth" key gives the azimuth.
  std::string facing = "auto";
  // compare: the layout's title; {model}, {animation}, {time} and {skinning} (the model's
  // descriptions) are replaced; without {skinning} one model other than lbs is added at the end
  // (several: each row's heading names its model).
  std::string title = "{model}   animation {animation}   t = {time} s";
  RenderSettings settings;
  CompareThresholds thresholds;
  std::filesystem::path expected;  // the expected image (need not exist: the case then fails)
  // The "method" and "methods" keys as given: checked against the skinning once the whole case
  // (defaults, then its own keys) is read.
  std::string method_key = "exact";
  std::vector<std::string> methods_key;
  bool methods_given = false;
};

struct CheckSpec {
  std::filesystem::path file;
  std::vector<CheckCase> cases;  // in the file's order
};

// What a SPEC may be and point at.
struct CheckSpecLimits {
  std::size_t max_spec_bytes = std::size_t{16} << 20;  // --max-spec-mb
  // --allow-outside-paths: expected images and models anywhere (not only inside the SPEC's
  // folder and the model folder).
  bool allow_outside_paths = false;
};

// Reads `file`:
//   {"expected_folder": "DIR" (relative to the SPEC's folder; default: the SPEC's folder),
//    "model_folder": "DIR" (where model paths resolve, relative to the SPEC's folder; default:
//                           the SPEC's folder; `model_folder` given here replaces it),
//    "defaults": {CASE KEYS},            (optional: every case starts from these)
//    "cases": [{"name": "...", CASE KEYS}, ...]}
// CASE KEYS: model (glTF path, relative to the model folder) or scene (built-in), bumps
// (built-in: its normal map, true/false), normal_maps (false: --no-normal-maps),
// normal_map_transform ("exact", "tbn"), mapped (error views of the mapped normals), animation,
// time (seconds, "worst" (default) or "bent", as --time), morph ({"NAME": W, ...}: as --morph
// NAME=W), smooth_missing_normals, skinning ("lbs"
// or "dqs"; for view compare also a list, ["lbs", "dqs"] or "lbs,dqs": one row per model; default
// `skinning`), method (the model's), view
// ("shaded", "error", "compare"), methods (compare: more than eq2 and eq3, or than rotation
// under dqs; not with several models), title, size ("WxH"), spp, facing ("auto" (default),
// "front", "back", "left", "right", as --facing), azimuth (instead of facing; not both in one
// object), elevation, fov, key,
// fill, rim, shadows, ambient, diffuse, specular, shininess, material ("uniform", "gltf"), tone
// ("shoulder", "none"), exposure, background ([r, g, b]), error_max
// (degrees or "auto"), focus (compare: "auto", "none" or a joint), diff (compare: true/false),
// reference ("exact", "recomputed", "limit"), rest_normals ("authored", "limit"), limit_creases
// (true/false: false is --no-limit-creases),
// fail, failpercent, hardfail, meanfail, expected (file in expected_folder; default NAME.png); or,
// instead of time and expected, times ([seconds, ...]): one case per time, named NAME_tT (T
// printed as %g) and compared with NAME_tT.png, e.g. the frames of an animation.
// Throws InputError naming the file and the case for anything wrong: not a regular file of at
// most limits.max_spec_bytes, not JSON (naming the byte, never echoing the file), an unknown
// key, a wrong type or range, a duplicate name, a model file that does not exist, and unless
// limits.allow_outside_paths an expected image outside the SPEC's folder or a model outside the
// model folder (once links and ".." are resolved).

CheckSpec read_check_spec(const std::filesystem::path& file,
                          const std::optional<std::filesystem::path>& model_folder = {},
                          SkinningModel skinning = SkinningModel::kLinearBlend,
                          const CheckSpecLimits& limits = {});

}  // namespace skinray
