// TODO(owner of the render subcommand): replace this file.
#include "renderer/cli/commands.h"

namespace skinray::cli {

void add_render_command(CLI::App& app, int& exit_code) {
  (void)exit_code;
  app.add_subcommand("render", "(in development)");
}

}  // namespace skinray::cli
