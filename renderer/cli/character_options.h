// Options every subcommand shares: which character ([MODEL | --scene NAME]), which animation
// and time; and loading it.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "scenes/gltf_loader.h"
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
  bool smooth_missing_normals = false;  // glTF primitives without NORMAL: smooth, not flat
  bool allow_outside_uris = false;      // buffer/image URIs may leave the model's folder
  int max_input_mb = 1024;              // most decoded data a model may produce, in MB (2^20 bytes)
  bool textures = true;  // decode the textures; false for commands that draw nothing (stats, pose)
};

// Adds MODEL, --scene, --anim, --time, --resolution, --smooth-missing-normals,
// --allow-outside-uris and --max-input-mb to `command`.
void add_character_options(CLI::App& command, CharacterOptions& options, bool with_time = true);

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
};

// Loads the built-in or the file and resolves --anim and --time. Throws InputError with a clear
// message (unknown scene, unknown animation, time outside the animation, bad file). Flat-shaded
// parts (glTF primitives without NORMAL) get one vertex per triangle corner in `character`, so
// that texture coordinates and mesh export index the prepared vertices.
LoadedCharacter load_character(const CharacterOptions& options);

// The method `name` given to `option` (--method, --methods). Throws InputError naming the
// option, the value and the methods there are.
NormalMethod method_option(const std::string& name, const char* option);

// What a still's title says about primitives without NORMAL: "" when there are none, else
// "   3 parts flat-shaded (no NORMAL, glTF 2.0)" or, with --smooth-missing-normals,
// "   missing normals smoothed (--smooth-missing-normals)".
std::string missing_normals_note(const LoadedCharacter& loaded, const PreparedCharacter& prepared);

}  // namespace skinray::cli
