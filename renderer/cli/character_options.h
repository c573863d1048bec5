// Options every subcommand shares: which character ([MODEL | --scene NAME]), which animation
// and time; and loading it.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "scenes/gltf_loader.h"
#include "scenes/limit_surface.h"
#include "skinning/character.h"
#include "skinning/posing.h"
#include "skinning/rest_preparation.h"

namespace skinray::cli {

struct CharacterOptions {
  std::string model;                    // glTF path; empty: built-in
  std::string scene;                    // built-in name; empty with no model: the default built-in
  std::string anim;                     // index or name; empty: the first animation
  std::optional<double> time;           // seconds; none: the character's showcase (most bent) time
  int resolution = 0;                   // built-in tessellation; 0: the default
  bool bumps = false;                   // built-in: with its normal map of bumps
  bool smooth_missing_normals = false;  // glTF primitives without NORMAL: smooth, not flat
  bool allow_outside_uris = false;      // buffer/image URIs may leave the model's folder
  int max_input_mb = 1024;              // most decoded data a model may produce, in MB (2^20 bytes)
  bool textures = true;  // decode the textures; false for commands that draw nothing (stats, pose)
  bool base_color_textures = true;  // with textures: false decodes the normal maps only (stats)
  // Generate MikkTSpace tangents for every primitive with NORMAL and UVs, not only those with
  // a normal map (pose --tangents).
  bool all_tangents = false;
  // --skinning: how the rest positions are posed (glTF: linear blend). `skinnings` holds every
  // model given (compare takes a list, "lbs,dqs"); `skinning` is the first.
  SkinningModel skinning = SkinningModel::kLinearBlend;
  std::vector<SkinningModel> skinnings = {SkinningModel::kLinearBlend};
};

// Adds MODEL, --scene, --anim, --time, --resolution, --bumps, --smooth-missing-normals,
// --allow-outside-uris, --max-input-mb and --skinning to `command`. With `several_skinnings`
// (compare) --skinning takes a comma-separated list of different models.
void add_character_options(CLI::App& command, CharacterOptions& options, bool with_time = true,
                           bool several_skinnings = false);

// "a,b,c" -> {"a", "b", "c"} ("" -> {""}).
std::vector<std::string> comma_separated(const std::string& text);
// The models `names` name, each once. Throws InputError starting with `what` (the option or key
// and its value) and naming the choices (`several`: a list is allowed).
std::vector<SkinningModel> skinning_models(const std::vector<std::string>& names,
                                           const std::string& what, bool several);
// --skinning TEXT: "lbs", "dqs" or (with `several`) a comma-separated list of different models.
// Throws InputError naming the option, the value and the choices for anything else.
std::vector<SkinningModel> parse_skinning_option(const std::string& text, bool several);

// "lbs, dqs": the skinning models' names.
std::string skinning_choices();

// What a still's title adds for the skinning: "" for linear blend skinning (what glTF says, so
// that its titles stay as they were), "   dual quaternion skinning" otherwise.
std::string skinning_title_note(SkinningModel skinning);

// Adds --smooth-missing-normals alone (for commands with their own character options).
void add_smooth_missing_normals_flag(CLI::App& command, bool& smooth_missing_normals);

// Adds --allow-outside-uris and --max-input-mb (positive integer) to a command that loads a
// model without the other character options.
void add_model_load_options(CLI::App& command, bool& allow_outside_uris, int& max_input_mb);
GltfLoadOptions gltf_load_options(bool allow_outside_uris, int max_input_mb);

struct LoadedCharacter {
  Character character;
  int animation = -1;              // -1: the character has no animation (rest pose)
  double time = 0.0;               // resolved time in seconds
  std::string label;               // "arm", "CesiumMan.glb"
  std::string animation_label;     // "bend", "#0", "(none)"
  PrepareOptions prepare_options;  // for prepare_character (--smooth-missing-normals)
  SkinningModel skinning = SkinningModel::kLinearBlend;  // options.skinning
};

// Loads the built-in or the file and resolves --anim and --time. Throws InputError with a clear
// message (unknown scene, unknown animation, time outside the animation, bad file). Flat-shaded
// parts (glTF primitives without NORMAL) get one vertex per triangle corner in `character`, so
// that texture coordinates and mesh export index the prepared vertices.
LoadedCharacter load_character(const CharacterOptions& options);

// --reference and --rest-normals (stats, compare, render, report): what the methods are
// measured against, and which rest normals they start from.
struct ReferenceOptions {
  std::string reference = "exact";  // exact | recomputed | limit
  std::string rest_normals;         // authored | limit; empty: limit with --reference limit
  bool no_limit_creases = false;    // --no-limit-creases
};
void add_reference_options(CLI::App& command, ReferenceOptions& options);

struct Reference {
  NormalMethod method = NormalMethod::kExact;  // kExact, kRecomputed or kLimit
  RestNormals rest_normals = RestNormals::kAuthored;
  LimitOptions limit;
  // The limit surface is built for the reference or for the rest normals.
  bool needs_limit() const {
    return method == NormalMethod::kLimit || rest_normals == RestNormals::kLimit;
  }
};
// Throws InputError naming the option, the value and the choices.
Reference parse_reference(const ReferenceOptions& options);

// prepare_character, with the limit surface when `reference` needs it.
PreparedCharacter prepare_for_reference(const LoadedCharacter& loaded, const Reference& reference);

// The methods to pose: `methods`, plus exact, the reference, and kLimit whenever the limit is
// built (then vs_limit is reported with --rest-normals limit alone too).
std::vector<NormalMethod> methods_with_reference(std::span<const NormalMethod> methods,
                                                 const Reference& reference);

// The options that give `reference` (" --reference limit --no-limit-creases"; "" for the
// defaults), for the commands a report names.
std::string reference_flags(const Reference& reference);

// What a still's title or a report says of the reference: "" for exact, else e.g.
// "   errors against the posed limit surface (rest normals: limit)".
std::string reference_note(const Reference& reference);

// The method `name` given to `option` (--method, --methods) under `skinning`. Throws InputError
// naming the option, the value and the model's methods for an unknown name or a method of the
// other model (eq2, eq3 and blended are linear blend skinning's, rotation is dual quaternion
// skinning's).
NormalMethod method_option(const std::string& name, const char* option,
                           SkinningModel skinning = SkinningModel::kLinearBlend);

// "exact, eq2, eq3, blended, recomputed": the model's methods.
std::string method_list(SkinningModel skinning);

// What a still's title says about primitives without NORMAL: "" when there are none, else
// "   3 parts flat-shaded (no NORMAL, glTF 2.0)" or, with --smooth-missing-normals,
// "   missing normals smoothed (--smooth-missing-normals)".
std::string missing_normals_note(const LoadedCharacter& loaded, const PreparedCharacter& prepared);

}  // namespace skinray::cli
