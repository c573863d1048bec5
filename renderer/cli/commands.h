// The skinray subcommands. Each add_*_command registers one CLI11 subcommand; its callback
// reports bad input by throwing InputError, which main turns into exit code 2.
#pragma once

#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace skinray::cli {

void add_info_command(CLI::App& app);
void add_stats_command(CLI::App& app);
void add_pose_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_turntable_command(CLI::App& app);
// `command_line`: how skinray was run (shell_command_line), which a report records.
void add_report_command(CLI::App& app, const std::string& command_line);
void add_check_command(CLI::App& app);
void add_bake_command(CLI::App& app);

// Thrown by `check` when cases fail (its results are printed): main exits 1, not 2.
class ChecksFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace skinray::cli
