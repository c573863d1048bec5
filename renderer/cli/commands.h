// The skinray subcommands. Each add_*_command registers one CLI11 subcommand whose callback
// stores its exit code in `exit_code` (0 success, 2 bad input or usage, 1 internal failure).
#pragma once

#include <CLI/CLI.hpp>

namespace skinray::cli {

void add_info_command(CLI::App& app, int& exit_code);
void add_stats_command(CLI::App& app, int& exit_code);
void add_pose_command(CLI::App& app, int& exit_code);
void add_render_command(CLI::App& app, int& exit_code);
void add_compare_command(CLI::App& app, int& exit_code);
void add_turntable_command(CLI::App& app, int& exit_code);

}  // namespace skinray::cli
