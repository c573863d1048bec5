// The options every subcommand shares, parsed into the library's requests: which character
// ([MODEL | --scene NAME]), which animation and time, how it is skinned and loaded
// (scenes/character_request.h), and what it is measured against (scenes/reference.h).
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

#include "scenes/character_request.h"
#include "scenes/reference.h"

namespace skinray::cli {

// Adds MODEL, --scene, --anim, --time, --morph, --resolution, --bumps, --smooth-missing-normals,
// --allow-outside-uris, --max-input-mb and --skinning to `command`. With `several_skinnings`
// (compare) --skinning takes a comma-separated list of different models.
void add_character_options(CLI::App& command, CharacterRequest& request, bool with_time = true,
                           bool several_skinnings = false);

// Adds --smooth-missing-normals alone (for commands with their own character options).
void add_smooth_missing_normals_flag(CLI::App& command, bool& smooth_missing_normals);

// Adds --allow-outside-uris and --max-input-mb (positive, in MB) to a command that loads a
// model without the other character options.
void add_model_load_options(CLI::App& command, bool& allow_outside_uris,
                            std::size_t& max_input_bytes);

// Adds --quiet: no load warnings on stderr (print_load_warnings).
void add_quiet_flag(CLI::App& command, bool& quiet);

// The loader's warnings (load_warnings: what was dropped or could not be read), one line each on
// stderr as "skinray: warning: FILE: ...", unless `quiet`. Every command that loads a character
// prints them once, as soon as it is loaded; its JSON lists them too.
void print_load_warnings(const LoadedCharacter& loaded, bool quiet);
// print_load_warnings as the callback StudyRequest::on_loaded (and check's) takes.
std::function<void(const LoadedCharacter&)> load_warning_printer(bool quiet);

// Adds --reference, --rest-normals and --no-limit-creases.
void add_reference_options(CLI::App& command, ReferenceOptions& options);

}  // namespace skinray::cli
