#include "scenes/character_request.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include "scenes/builtin_characters.h"
#include "skinning/animation.h"
#include "skinning/base/input_error.h"
#include "skinning/base/parse_integer.h"
#include "skinning/base/printable.h"
#include "skinning/name_match.h"
#include "skinning/posing.h"
#include "skinning/worst_time.h"

namespace skinray {

GltfLoadOptions gltf_load_options(bool allow_outside_uris, std::size_t max_input_bytes) {
  GltfLoadOptions options;
  options.allow_outside_uris = allow_outside_uris;
  options.max_input_bytes = max_input_bytes;
  return options;
}

std::string_view time_rule_name(TimeRule rule) {
  switch (rule) {
    case TimeRule::kWorst:
      return "worst";
    case TimeRule::kBent:
      return "bent";
    case TimeRule::kGiven:
      return "given";
    case TimeRule::kNone:
      return "none";
  }
  return "none";
}

NormalMethod first_approximation(SkinningModel skinning) {
  return default_compared_methods(skinning).front();
}

std::string time_rule_note(TimeRule rule, SkinningModel skinning) {
  if (rule == TimeRule::kWorst)
    return " (the worst error of " + std::string(method_name(first_approximation(skinning))) + ")";
  if (rule == TimeRule::kBent) return " (the most bent pose)";
  return "";
}

void parse_time(const std::string& text, CharacterRequest& request, const std::string& option) {
  if (text == "worst" || text == "bent") {
    request.time.reset();
    request.time_rule = text == "worst" ? TimeRule::kWorst : TimeRule::kBent;
    return;
  }
  char* end = nullptr;
  const double seconds = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(seconds) || std::abs(seconds) > 1e9)
    throw InputError(option + " '" + printable(text) +
                     "': expected worst, bent or seconds (a finite number within 1e9)");
  request.time = seconds;
}

MorphSetting parse_morph_setting(const std::string& text, const std::string& option) {
  const std::size_t equals = text.rfind('=');
  MorphSetting setting;
  if (equals != std::string::npos && equals > 0) {
    setting.target = text.substr(0, equals);
    const std::string value = text.substr(equals + 1);
    char* end = nullptr;
    const double weight = std::strtod(value.c_str(), &end);
    if (!value.empty() && *end == '\0' && std::isfinite(weight) && std::abs(weight) <= 1e6) {
      setting.weight = static_cast<float>(weight);
      return setting;
    }
  }
  throw InputError(option + " '" + printable(text) +
                   "': expected NAME=WEIGHT (a morph target's name or index, a finite weight "
                   "within 1e6)");
}

void apply_morph_settings(Character& character, const std::vector<MorphSetting>& settings) {
  if (settings.empty()) return;
  std::vector<std::string> names;  // every target's name, once
  std::size_t most_targets = 0;
  for (const Node& node : character.nodes) {
    most_targets = std::max(most_targets, node.morph_weights.size());
    for (const std::string& name : node.morph_target_names)
      if (!name.empty() && std::find(names.begin(), names.end(), name) == names.end())
        names.push_back(name);
  }
  if (most_targets == 0)
    throw InputError(character.source + ": --morph " + printable(settings.front().target) +
                     ": it has no morph targets");
  for (const MorphSetting& setting : settings) {
    const std::optional<int64_t> index =
        parse_integer(setting.target, 0, int64_t(most_targets) - 1);
    const NameMatch match = match_name(setting.target, names);
    bool matched = false;
    for (Node& node : character.nodes)
      for (std::size_t k = 0; k < node.morph_weights.size(); ++k) {
        const bool named = match.exact && node.morph_target_names[k] == setting.target;
        if (!named && !(!match.exact && index && std::size_t(*index) == k)) continue;
        node.morph_weight_overrides.resize(node.morph_weights.size(),
                                           std::numeric_limits<float>::quiet_NaN());
        node.morph_weight_overrides[k] = setting.weight;
        matched = true;
      }
    if (!matched)
      throw InputError(character.source + ": --morph: " +
                       unmatched_name_message("morph target", setting.target, names, match,
                                              "skinray info " + character.source + " lists them"));
  }
}

namespace {

int resolve_animation(const Character& character, const std::string& anim) {
  if (character.animations.empty()) {
    if (!anim.empty())
      throw InputError(character.source + ": --anim " + anim + ": the file has no animations");
    return -1;
  }
  if (anim.empty()) return 0;
  std::vector<std::string> names, listed;
  for (std::size_t i = 0; i < character.animations.size(); ++i) {
    names.push_back(character.animations[i].name);
    listed.push_back(std::to_string(i) + (names[i].empty() ? " (unnamed)" : " '" + names[i] + "'"));
  }
  const NameMatch match = match_name(anim, names);
  if (match.exact) return static_cast<int>(match.names.front());
  if (const std::optional<int64_t> index =
          parse_integer(anim, 0, int64_t(character.animations.size()) - 1))
    return static_cast<int>(*index);
  throw InputError(character.source + ": " +
                   unmatched_name_message("animation", anim, names, match,
                                          "skinray info " + character.source + " lists them",
                                          listed));
}

}  // namespace

std::string animation_label(const Character& character, int animation) {
  if (animation < 0) return "(none)";
  const std::string& name = character.animations[static_cast<std::size_t>(animation)].name;
  return name.empty() ? "#" + std::to_string(animation) : name;
}

LoadedCharacter load_character(const CharacterRequest& request) {
  LoadedCharacter loaded;
  if (!request.model.empty()) {
    GltfLoadOptions load = gltf_load_options(request.allow_outside_uris, request.max_input_bytes);
    load.load_textures = request.textures;
    load.load_base_color_textures = request.base_color_textures;
    load.load_metallic_roughness_textures = request.metallic_roughness_textures;
    if (request.all_tangents) load.tangents = TangentGeneration::kTextured;
    loaded.character = load_gltf(request.model, load);
    loaded.label = std::filesystem::path(request.model).filename().string();
  } else {
    const std::string name =
        request.scene.empty() ? std::string(kDefaultBuiltinCharacter) : request.scene;
    loaded.character = make_builtin_character(
        name, request.resolution > 0 ? request.resolution : kDefaultBuiltinResolution,
        {.bumps = request.bumps});
    loaded.label = name;
  }
  loaded.prepare_options.smooth_missing_normals = request.smooth_missing_normals;
  loaded.skinning = request.skinning();
  unweld_flat_shaded_parts(loaded.character, loaded.prepare_options);
  apply_morph_settings(loaded.character, request.morphs);
  const Character& character = loaded.character;
  loaded.animation = resolve_animation(character, request.anim);
  if (loaded.animation < 0) {
    loaded.animation_label = "(none)";
    loaded.time_rule = TimeRule::kNone;
    if (request.time && *request.time != 0.0)
      throw InputError(character.source + ": --time given but there is no animation");
    return loaded;
  }
  const Animation& animation = character.animations[loaded.animation];
  loaded.animation_label = animation_label(character, loaded.animation);
  if (request.time) {
    if (!std::isfinite(*request.time))
      throw InputError("--time must be a finite number of seconds");
    // The clip is [0, end] (glTF: channels clamp to their first and last keys). The end key
    // is a float: allow its rounding there.
    const double end = animation.end_time();
    const double slack = 1e-6 * std::max(1.0, end);
    if (*request.time < 0.0 || *request.time > end + slack) {
      std::ostringstream message;
      message << character.source << ": --time " << *request.time << " is outside animation '"
              << loaded.animation_label << "' (0 to " << end << " s)";
      throw InputError(message.str());
    }
    loaded.time = *request.time;
    loaded.time_rule = TimeRule::kGiven;
  } else if (request.time_rule == TimeRule::kWorst) {
    loaded.time = 0.0;  // resolve_worst_time sets it
    loaded.time_rule = TimeRule::kWorst;
  } else {
    loaded.time_rule = TimeRule::kBent;
    loaded.time = character.showcase_time && loaded.animation == 0
                      ? *character.showcase_time
                      : most_bent_time(character, loaded.animation);
  }
  return loaded;
}

void resolve_worst_time(LoadedCharacter& loaded, const PreparedCharacter& prepared,
                        const ParallelRanges& parallel) {
  if (loaded.time_rule != TimeRule::kWorst) return;
  loaded.time = worst_error_time(prepared, loaded.animation, first_approximation(loaded.skinning),
                                 loaded.skinning, parallel)
                    .time;
}

}  // namespace skinray
