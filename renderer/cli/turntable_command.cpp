// TODO(owner of the turntable subcommand): replace this file.
#include "renderer/cli/commands.h"

namespace skinray::cli {

void add_turntable_command(CLI::App& app, int& exit_code) {
  (void)exit_code;
  app.add_subcommand("turntable", "(in development)");
}

}  // namespace skinray::cli
