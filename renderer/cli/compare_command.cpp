// TODO(owner of the compare subcommand): replace this file.
#include "renderer/cli/commands.h"

namespace skinray::cli {

void add_compare_command(CLI::App& app, int& exit_code) {
  (void)exit_code;
  app.add_subcommand("compare", "(in development)");
}

}  // namespace skinray::cli
