// Options every subcommand shares: which character ([MODEL | --scene NAME]), which animation
// and time; and loading it.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "scenes/gltf_loader.h"
#include "skinning/character.h"

namespace skinray::cli {

struct CharacterOptions {
  std::string model;                // glTF path; empty: built-in
  std::string scene;                // built-in name; empty with no model: the default built-in
  std::string anim;                 // index or name; empty: the first animation
  std::optional<double> time;       // seconds; none: the character's showcase (most bent) time
  int resolution = 0;               // built-in tessellation; 0: the default
  bool allow_outside_uris = false;  // buffer/image URIs may leave the model's folder
  int max_input_mb = 1024;          // most decoded data a model may produce, in MB (2^20 bytes)
};

// Adds MODEL, --scene, --anim, --time, --resolution, --allow-outside-uris and --max-input-mb
// to `command`.
void add_character_options(CLI::App& command, CharacterOptions& options, bool with_time = true);

// Adds --allow-outside-uris and --max-input-mb (positive integer) to a command that loads a
// model without the other character options.
void add_model_load_options(CLI::App& command, bool& allow_outside_uris, int& max_input_mb);
GltfLoadOptions gltf_load_options(bool allow_outside_uris, int max_input_mb);

struct LoadedCharacter {
  Character character;
  int animation = -1;           // -1: the character has no animation (rest pose)
  double time = 0.0;            // resolved time in seconds
  std::string label;            // "arm", "CesiumMan.glb"
  std::string animation_label;  // "bend", "#0", "(none)"
};

// Loads the built-in or the file and resolves --anim and --time. Throws InputError with a clear
// message (unknown scene, unknown animation, time outside the animation, bad file).
LoadedCharacter load_character(const CharacterOptions& options);

}  // namespace skinray::cli
