// The skinray subcommands. Each add_*_command registers one CLI11 subcommand; its callback
// reports bad input by throwing InputError, which main turns into exit code 2.
#pragma once

#include <CLI/CLI.hpp>

namespace skinray::cli {

void add_info_command(CLI::App& app);
void add_stats_command(CLI::App& app);
void add_pose_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_turntable_command(CLI::App& app);
void add_report_command(CLI::App& app);

}  // namespace skinray::cli
