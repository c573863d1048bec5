// TODO(owner of the stats subcommand): replace this file.
#include "renderer/cli/commands.h"

namespace skinray::cli {

void add_stats_command(CLI::App& app, int& exit_code) {
  (void)exit_code;
  app.add_subcommand("stats", "(in development)");
}

}  // namespace skinray::cli
