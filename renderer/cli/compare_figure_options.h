// The options that say what a comparison still shows (--methods, --focus, --diff), added with one
// text to every command that makes one (compare, report): same names, same help, same checks.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace skinray::cli {

struct CompareFigureOptions {
  std::vector<std::string> methods;  // added to eq2 and eq3 (compared_methods checks them)
  std::string focus = "auto";        // auto, none or a joint name (focus_request checks it)
  bool diff = false;                 // the luminance difference panels
};

// Adds --methods (comma-separated), --focus and --diff to `command`.
void add_compare_figure_options(CLI::App& command, CompareFigureOptions& options);

}  // namespace skinray::cli
