// TODO(owner of the info subcommand): replace this file.
#include "renderer/cli/commands.h"

namespace skinray::cli {

void add_info_command(CLI::App& app, int& exit_code) {
  (void)exit_code;
  app.add_subcommand("info", "(in development)");
}

}  // namespace skinray::cli
