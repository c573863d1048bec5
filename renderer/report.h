// `skinray report`: one folder to share. index.html (static HTML, no script, nothing from the
// network): a summary first (the time and region shown, each approximation's share of the
// visible surface over 5 and 15 degrees, flipped normals, which method to use by a stated rule,
// how the report was made), the character's facts and loading notes, the comparison still as
// `compare` makes it (by default close-ups of the worst visible joint) with thumbnails of the
// three worst regions' close-ups, the whole-character and per-joint error tables, every
// animation at its worst time, the error distributions and (with an animation) the p95, p99,
// max and share over 15 degrees over time as SVG charts, a short turntable GIF and the
// statistics as JSON (summary.json, stats.json, compare.json).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "renderer/tracing/render_settings.h"
#include "scenes/character_request.h"
#include "scenes/reference.h"

namespace skinray {

struct ReportRequest {
  CharacterRequest character;
  Reference reference;
  RenderSettings settings;                            // the comparison still's
  std::string facing = "auto";                        // StudyRequest::facing
  int turntable_frames = 24;                          // 0 leaves the GIF out
  int turntable_width = 320, turntable_height = 240;  // each panel of the GIF
  double fps = 12.0;
  // What the still shows, as compare's --methods, --focus and --diff (compared_methods,
  // focus_request check them).
  std::vector<std::string> methods = {};
  std::string focus = "auto";
  bool diff = false;
  // How the report was made, for its summary: the command line (quoted for a shell) and
  // skinray's version line; the date is the time of writing.
  std::string command_line = {}, version = {};
  std::string output = "report";     // the folder
  std::size_t max_memory_bytes = 0;  // the still's images (Study); 0: half of the physical memory
  // StudyRequest::on_loaded: the command prints the load warnings (the page lists them too).
  std::function<void(const LoadedCharacter&)> on_loaded = {};
};

// Writes the report's folder: complete under `output` or not at all (AtomicFolder); an earlier
// report under that name is replaced in one step, and any other non-empty folder is refused.
// Throws InputError (before any work for a bad folder or an output too large for memory).
void write_report(const ReportRequest& request);

}  // namespace skinray
