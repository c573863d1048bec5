// Which character a command works on ([MODEL | --scene NAME]), which animation and time, how it
// is skinned; and loading it. Filled by the command line (renderer/cli/character_options.h) or
// by a `check` SPEC case; no option parsing here.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scenes/gltf_loader.h"
#include "skinning/character.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"
#include "skinning/rest_preparation.h"

namespace skinray {

// How a command's time is chosen when none is given (--time worst|bent): the moment of the
// largest area-weighted error of the first approximation against exact (skinning/worst_time.h),
// or the most bent pose (skinning/animation.h). kGiven: the seconds given; kNone: no animation.
enum class TimeRule { kWorst, kBent, kGiven, kNone };
// "worst", "bent", "given", "none": the JSON's time_rule.
std::string_view time_rule_name(TimeRule rule);
// What a caption adds after the time for the rule that chose it: " (the worst error of eq2)",
// " (the most bent pose)", "" (given or none: the time alone says it).
std::string time_rule_note(TimeRule rule, SkinningModel skinning);
// The method whose error kWorst maximizes: the first compared approximation of `skinning`
// (eq2 for linear blend skinning, rotation for dual quaternions).
NormalMethod first_approximation(SkinningModel skinning);

// --morph NAME=W: weight W for the morph target NAME (a target's name, or its index) of every
// mesh that has it, over the file's and the animation's weights.
struct MorphSetting {
  std::string target;
  float weight = 0.0f;
};

// Reads "NAME=W" (W a finite number within 1e6); throws InputError naming `option` otherwise.
MorphSetting parse_morph_setting(const std::string& text, const std::string& option);

// Sets Node::morph_weight_overrides of `character` for each setting. Throws InputError naming
// the character's source when it has no morph targets, or when a name (or index) matches no
// target, suggesting the closest names.
void apply_morph_settings(Character& character, const std::vector<MorphSetting>& settings);

struct CharacterRequest {
  std::string model;           // glTF path; empty: built-in
  std::string scene;           // built-in name; empty with no model: the default built-in
  std::string anim;            // index or name; empty: the first animation
  std::optional<double> time;  // seconds; none: chosen by `time_rule`
  TimeRule time_rule = TimeRule::kWorst;  // without `time`: kWorst or kBent
  int resolution = 0;                     // built-in tessellation; 0: the default
  bool bumps = false;                     // built-in: with its normal map of bumps
  bool smooth_missing_normals = false;    // glTF primitives without NORMAL: smooth, not flat
  bool allow_outside_uris = false;        // buffer/image URIs may leave the model's folder
  std::size_t max_input_bytes = std::size_t{1024} << 20;  // most decoded data a model may produce
  bool textures = true;  // decode the textures; false for commands that draw nothing (stats, pose)
  bool base_color_textures = true;  // with textures: false decodes the normal maps only (stats)
  // With base_color_textures: also the metallic-roughness textures (`--material gltf`).
  bool metallic_roughness_textures = false;
  // Generate MikkTSpace tangents for every primitive with NORMAL and UVs, not only those with
  // a normal map (pose --tangents).
  bool all_tangents = false;
  // How the rest positions are posed (glTF: linear blend): every model asked for (compare takes a
  // list, "lbs,dqs", one row each), at least one.
  std::vector<SkinningModel> skinnings = {SkinningModel::kLinearBlend};
  std::vector<MorphSetting> morphs;  // --morph, in the order given (a later one wins)
  // The first model: the one of a command that takes one.
  SkinningModel skinning() const { return skinnings.front(); }
};

// Reads a time's text into `request` (--time, a SPEC's "time"): "worst" and "bent" set
// time_rule, anything else must be seconds, a finite number within 1e9, and sets time. Throws
// InputError naming `option` for any other text.
void parse_time(const std::string& text, CharacterRequest& request, const std::string& option);

// The loader's options for a request's file: its URI rule and input budget.
GltfLoadOptions gltf_load_options(bool allow_outside_uris, std::size_t max_input_bytes);

struct LoadedCharacter {
  Character character;
  int animation = -1;                    // -1: the character has no animation (rest pose)
  double time = 0.0;                     // resolved time in seconds (kWorst: by resolve_worst_time)
  TimeRule time_rule = TimeRule::kNone;  // what chose `time`
  std::string label;                     // "arm", "CesiumMan.glb"
  std::string animation_label;           // "bend", "#0", "(none)"
  PrepareOptions prepare_options;        // for prepare_character (--smooth-missing-normals)
  SkinningModel skinning = SkinningModel::kLinearBlend;  // request.skinning()
};

// What outputs call animation `animation` of `character`: its name, "#2" without one, "(none)"
// for -1.
std::string animation_label(const Character& character, int animation);

// Loads the built-in or the file and resolves the animation and the time, but for kWorst, which
// needs the prepared rest data: resolve_worst_time then sets it (until then `time` is 0, where
// every clip starts). A given time must lie in [0, end_time()] of the clip (glTF: each channel
// clamps to its first and last keys, so a time before the first key is valid). Throws
// InputError with a clear message (unknown scene, unknown animation, time outside [0, end],
// bad file).
// Flat-shaded parts (glTF primitives without NORMAL) get one vertex per triangle corner in
// `character`, so that texture coordinates and mesh export index the prepared vertices.
LoadedCharacter load_character(const CharacterRequest& request);

// For loaded.time_rule kWorst: loaded.time = worst_error_time of first_approximation(
// loaded.skinning) on `prepared` (the loaded character's); nothing for the other rules. Every
// command that poses calls it once it has prepared the character.
void resolve_worst_time(LoadedCharacter& loaded, const PreparedCharacter& prepared,
                        const ParallelRanges& parallel = {});

}  // namespace skinray
