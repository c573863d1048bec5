// skinray turntable: the camera orbits the character while its animation plays once (or a pose
// is held), one PNG per frame, resumable and splittable; optionally a GIF or an MP4.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/frame_selection.h"
#include "renderer/cli/render_options.h"
#include "renderer/cli/turntable_progress.h"
#include "renderer/cli/turntable_setup.h"
#include "renderer/compare_still.h"
#include "renderer/embree_device.h"
#include "renderer/turntable.h"
#include "renderer/video_output.h"
#include "scenes/atomic_file.h"
#include "skinning/posing.h"
#include "skinning/timer.h"

namespace skinray::cli {

namespace {

namespace fs = std::filesystem;

struct TurntableCommand {
  CharacterOptions character;
  RenderSettings settings;
  int frames = 24;
  float orbit_deg = 360.0f;
  std::string method = "exact";
  bool compare = false;
  std::vector<std::string> methods;  // --compare: added to eq2 and eq3
  std::string range, shard;
  std::string gif, mp4;
  double fps = 12.0;
  std::string output;
};

std::string frame_list(const std::vector<int>& frames) {
  std::string text;
  for (std::size_t i = 0; i < frames.size() && i < 10; ++i)
    text += (i ? ", " : "") + std::to_string(frames[i]);
  if (frames.size() > 10) text += ", ... (" + std::to_string(frames.size()) + " in all)";
  return text;
}

// A GIF or MP4 path must be writable before any frame is rendered: its folder exists (or is
// the frame folder, which the run creates) and it is not a folder itself.
void check_assembly_path(const std::string& path, const fs::path& frame_folder) {
  if (path.empty()) return;
  const fs::path file(path);
  const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::exists(parent, ec) &&
      fs::weakly_canonical(parent, ec) == fs::weakly_canonical(frame_folder, ec))
    return;
  const AtomicOutput probe(file);  // throws InputError for a missing or unwritable folder
}

void run_turntable(const TurntableCommand& options) {
  const Timer wall;
  // Checked before any work, so that a missing tool does not cost a whole render.
  std::optional<fs::path> ffmpeg;
  if (!options.mp4.empty()) {
    ffmpeg = find_on_path("ffmpeg", std::getenv("PATH"));
    if (!ffmpeg)
      throw InputError("--mp4 " + options.mp4 +
                       ": ffmpeg is not on PATH, so no MP4 can be made; install ffmpeg, or "
                       "leave out --mp4 (the frames and --gif do not need it)");
  }
  TurntableJob job;
  job.compare = options.compare;
  if (options.compare)
    job.compared = compared_methods(options.methods);
  else
    job.method = method_option(options.method, "--method");
  job.frames = select_frames(
      {.frame_count = options.frames, .range = options.range, .shard = options.shard});
  const fs::path folder = options.output;
  check_assembly_path(options.gif, folder);
  check_assembly_path(options.mp4, folder);
  // Two frames are in memory at once: one traced while the last one is written.
  check_output_memory(options.settings,
                      2 * (options.compare ? compare_panel_count(job.compared) : 1));

  const auto threads = limit_threads(options.settings.threads);

  const LoadedCharacter loaded = load_character(options.character);
  const PreparedCharacter prepared = prepare_character(loaded.character, loaded.prepare_options);
  job.prepared = &prepared;
  job.animation = loaded.animation;
  job.settings = options.settings;
  job.motion = turntable_motion(loaded, options.character.time.has_value(), options.frames,
                                options.settings.framing.azimuth_deg, options.orbit_deg);
  job.title = loaded.label + ", animation " + loaded.animation_label +
              missing_normals_note(loaded, prepared);
  job.folder = folder;

  // Everything is checked: only now is the folder made (a failed run leaves nothing behind).
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (!fs::is_directory(folder))
    throw InputError(options.output + ": cannot create the output folder" +
                     (ec ? ": " + ec.message() : std::string()));
  const LeftoverTemps leftovers = remove_leftover_temps(folder);
  if (!leftovers.removed.empty())
    std::fprintf(stderr, "removed %zu temporary file(s) of killed runs on this host\n",
                 leftovers.removed.size());
  for (const fs::path& path : leftovers.ignored)
    std::fprintf(stderr, "ignored %s (another host's or a running process's temporary file)\n",
                 path.c_str());

  const int selected = static_cast<int>(job.frames.size());
  job.frames = frames_to_render(folder, job.frames);
  const int skipped = selected - static_cast<int>(job.frames.size());

  EmbreeDevice device;
  TurntableProgress progress(static_cast<int>(job.frames.size()), ::isatty(2) == 1);
  job.on_frame_written = [&progress](int) { progress.frame_done(); };
  const TurntableResult result = render_turntable(device, job);
  progress.finish();
  std::printf("%s\n",
              turntable_summary(result.rendered, skipped, result.times, wall.seconds()).c_str());

  if (options.gif.empty() && options.mp4.empty()) return;
  std::vector<int> all(options.frames);
  for (int k = 0; k < options.frames; ++k) all[k] = k;
  const std::vector<int> missing = frames_to_render(folder, all);
  if (!missing.empty())
    throw InputError(options.output + ": cannot assemble " +
                     (options.gif.empty() ? "--mp4" : "--gif") + ": frames " + frame_list(missing) +
                     " are not rendered yet (render the other --range or --shard parts first)");
  if (!options.gif.empty()) {
    std::vector<fs::path> paths;
    for (int k : all) paths.push_back(frame_path(folder, k));
    write_gif(paths, options.gif, options.fps);
    std::printf("wrote %s (%d frames at %g fps)\n", options.gif.c_str(), options.frames,
                options.fps);
  }
  if (ffmpeg) {
    write_mp4(*ffmpeg, folder, options.frames, options.fps, options.mp4);
    std::printf("wrote %s (%d frames at %g fps, ffmpeg %s)\n", options.mp4.c_str(), options.frames,
                options.fps, ffmpeg->c_str());
  }
}

}  // namespace

void add_turntable_command(CLI::App& app) {
  auto options = std::make_shared<TurntableCommand>();
  CLI::App* command = app.add_subcommand(
      "turntable",
      "Render an orbiting-camera animation, one PNG per frame (DIR/frame_0000.png ...): the "
      "animation plays once over the frames, or --time holds one pose. A rerun skips frames "
      "already complete (remove DIR to re-render with other settings); --range and --shard "
      "split the work between jobs.");
  add_character_options(*command, options->character);
  command->get_option("--time")->description(
      "hold this pose (seconds into the animation) while the camera turns; default: the "
      "animation plays once over the frames");
  command->add_option("--frames", options->frames, "number of frames of the whole turntable")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  command
      ->add_option("--orbit", options->orbit_deg,
                   "degrees the camera turns over the frames (from --azimuth)")
      ->check(finite_number())
      ->capture_default_str();
  CLI::Option* method =
      command->add_option("--method", options->method, "exact, eq2, eq3, blended or recomputed")
          ->capture_default_str();
  CLI::Option* compare = command->add_flag(
      "--compare", options->compare,
      "each frame is the comparison layout (exact, the --methods, their error views)");
  compare->excludes(method);
  command
      ->add_option("--methods", options->methods,
                   "with --compare: more methods after eq2 and eq3, comma-separated: blended, "
                   "recomputed")
      ->delimiter(',')
      ->needs(compare);
  command->add_option("--range", options->range,
                      "render frames A-B only (inclusive, 0-based), e.g. 0-11");
  command->add_option("--shard", options->shard,
                      "render frames whose index modulo N is K, e.g. 1/4 (job arrays)");
  command->add_option("--gif", options->gif,
                      "also assemble all frames into this animated GIF (needs every frame)");
  command->add_option("--mp4", options->mp4,
                      "also encode all frames into this H.264 MP4 with ffmpeg (must be on PATH)");
  command->add_option("--fps", options->fps, "frames per second of --gif and --mp4")
      ->check(CLI::Range(0.01, 100.0))
      ->check(finite_number())
      ->capture_default_str();
  command->add_option("-o,--output", options->output, "folder for the frames (created if needed)")
      ->required();
  add_render_options(*command, options->settings);
  command->callback([options] { run_turntable(*options); });
}

}  // namespace skinray::cli
