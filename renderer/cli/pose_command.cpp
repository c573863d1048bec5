// TODO(owner of the pose subcommand): replace this file.
#include "renderer/cli/commands.h"

namespace skinray::cli {

void add_pose_command(CLI::App& app, int& exit_code) {
  (void)exit_code;
  app.add_subcommand("pose", "(in development)");
}

}  // namespace skinray::cli
