// skinray report: one folder to share (renderer/report.h).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/compare_figure_options.h"
#include "renderer/cli/render_options.h"
#include "renderer/cli/version.h"
#include "renderer/report.h"
#include "renderer/study_options.h"
#include "skinning/base/timer.h"

namespace skinray::cli {

namespace {

struct ReportCommand {
  ReportRequest request;
  ReferenceOptions reference;
  ProcessOptions process;
  CompareFigureOptions figure;  // --methods, --focus, --diff, as compare takes them
  std::string turntable_size = "320x240";
  bool quiet = false;
};

void run_report(ReportCommand options) {
  const Timer timer;
  ReportRequest& request = options.request;
  parse_size(options.turntable_size, request.turntable_width, request.turntable_height);
  request.reference = parse_reference(options.reference);
  request.max_memory_bytes = options.process.max_memory_bytes();
  const auto threads = limit_threads(options.process.threads);
  request.on_loaded = load_warning_printer(options.quiet);
  request.methods = options.figure.methods;
  request.focus = options.figure.focus;
  request.diff = options.figure.diff;
  request.version = version_line();
  write_report(request);
  std::printf("wrote %s (open %s in a browser) in %.2f s\n", request.output.c_str(),
              (std::filesystem::path(request.output) / "index.html").c_str(), timer.seconds());
}

}  // namespace

void add_report_command(CLI::App& app, const std::string& command_line) {
  auto options = std::make_shared<ReportCommand>();
  options->request.command_line = command_line;
  CLI::App* command = app.add_subcommand(
      "report",
      "A report to share: DIR/index.html with a summary (which method to use, by a stated "
      "rule), the comparison still (--methods, --focus, --diff and --time as for compare) and "
      "its worst regions' close-ups, per-joint errors, every animation at its worst time, "
      "error plots, a short turntable GIF and the statistics as JSON. Static HTML, no script, "
      "opens "
      "from disk. DIR appears complete or not at all; an earlier report there is replaced.");
  add_character_options(*command, options->request.character);
  add_quiet_flag(*command, options->quiet);
  add_reference_options(*command, options->reference);
  command->add_option("-o,--output", options->request.output, "report folder")
      ->capture_default_str();
  command
      ->add_option("--turntable-frames", options->request.turntable_frames,
                   "frames of the turntable GIF (0 leaves it out)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  command
      ->add_option("--turntable-size", options->turntable_size,
                   "panel size of the turntable GIF, WxH")
      ->capture_default_str();
  add_compare_figure_options(*command, options->figure);
  add_render_options(*command, options->request.settings, options->process,
                     &options->request.facing);
  command->callback([options] { run_report(*options); });
}

}  // namespace skinray::cli
