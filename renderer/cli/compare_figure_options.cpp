#include "renderer/cli/compare_figure_options.h"

#include "renderer/cli/method_help.h"

namespace skinray::cli {

void add_compare_figure_options(CLI::App& command, CompareFigureOptions& options) {
  command
      .add_option("--methods", options.methods,
                  "more methods to compare with exact after " + compared_list() +
                      ", comma-separated: " + addable_list())
      ->delimiter(',');
  command
      .add_option("--focus", options.focus,
                  "close-ups under the full figures: auto (the joint that puts the most error of "
                  "the first compared method on screen in the full view: its pixels' angle to "
                  "exact above 2 degrees, summed), a joint name, or none")
      ->capture_default_str();
  command.add_flag("--diff", options.diff,
                   "also, per compared method, its shaded image's luminance (Rec. 709) minus "
                   "exact's: blue darker, red brighter, on a symmetric scale of its own (the "
                   "99th percentile of |difference| rounded up to a 1-2-5 step)");
}

}  // namespace skinray::cli
