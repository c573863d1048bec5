// Misspelled names on the command line: an unknown command or long option is refused before
// parsing with the closest known name ("compar": did you mean compare?), instead of CLI11's
// "A subcommand is required" or a misread positional argument.
#pragma once

#include <CLI/CLI.hpp>

namespace skinray::cli {

// Throws InputError, before any parsing, for a first argument that is neither an option nor a
// command of `app`, and for a long option (--name or --name=value, before a bare "--") that the
// chosen command does not have; the message names it and suggests the closest
// (closest_name, skinning/name_match.h). Leaves
// everything else (values, short options, positional arguments) to CLI11.
void check_command_line_names(CLI::App& app, int argc, const char* const* argv);

}  // namespace skinray::cli
