// skinray: how wrong the usual ways of skinning normals are, in pictures and numbers.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>

#include <CLI/CLI.hpp>

#include "renderer/cli/command_line.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/method_help.h"
#include "renderer/cli/name_suggestions.h"
#include "renderer/cli/output_names.h"
#include "renderer/cli/signal_cleanup.h"
#include "renderer/cli/version.h"
#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"

int main(int argc, char** argv) {
  skinray::cli::clean_up_on_signals();  // first: before any other thread starts
  CLI::App app{skinray::cli::app_description()};
  app.set_version_flag("--version", skinray::cli::version_text,
                       "version, git commit, Embree and OpenImageIO versions, kernels");
  app.require_subcommand(1);
  skinray::cli::add_info_command(app);
  skinray::cli::add_stats_command(app);
  skinray::cli::add_pose_command(app);
  skinray::cli::add_render_command(app);
  skinray::cli::add_compare_command(app);
  skinray::cli::add_turntable_command(app);
  skinray::cli::add_report_command(app, skinray::cli::shell_command_line(argc, argv));
  skinray::cli::add_check_command(app);
  skinray::cli::add_bake_command(app);
  skinray::cli::check_output_names(app);  // a folder or a wrong extension, before any work
  try {
    // Misspelled commands and options first, with the closest name (CLI11 would misread them).
    skinray::cli::check_command_line_names(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // usage errors: unknown option, bad value
  } catch (const skinray::InputError& e) {
    // The library says which rule refused the input; the command line names its option.
    const char* option = "";
    if (e.rule() == skinray::InputError::Rule::kModelFolder)
      option = " (--allow-outside-uris permits it)";
    else if (e.rule() == skinray::InputError::Rule::kInputBudget)
      option = " (--max-input-mb)";
    std::fprintf(stderr, "skinray: error: %s%s\n", skinray::printable(e.what()).c_str(), option);
    return 2;
  } catch (const std::bad_alloc&) {
    // Not exit 1, which says that a check failed.
    std::fprintf(stderr, "skinray: error: out of memory (lower --size or --spp, or the input)\n");
    return 2;
  } catch (const skinray::cli::ChecksFailed& e) {
    std::fprintf(stderr, "skinray: %s\n", skinray::printable(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skinray: internal error: %s\n", skinray::printable(e.what()).c_str());
    return 1;
  }
  // Printed results (stats --json > file) are output too: a full disk must not pass silently.
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "skinray: error: standard output: cannot write: %s\n",
                 std::strerror(errno ? errno : EIO));
    return 2;
  }
  return 0;
}
