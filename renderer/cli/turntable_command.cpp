// skinray turntable: the camera orbits the character while its animation plays once (or a pose
// is held), one PNG per frame, resumable and splittable; optionally a GIF or an MP4.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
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
#include "renderer/cli/method_help.h"
#include "renderer/cli/render_options.h"
#include "renderer/cli/turntable_progress.h"
#include "renderer/figures/compare_still.h"
#include "renderer/images/video_output.h"
#include "renderer/study.h"
#include "renderer/study_options.h"
#include "renderer/tracing/kernel_report.h"
#include "renderer/turntable/turntable.h"
#include "renderer/turntable/turntable_assembly.h"
#include "scenes/atomic_file.h"
#include "skinning/base/timer.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

namespace fs = std::filesystem;

struct TurntableCommand {
  CharacterRequest character;
  RenderSettings settings;
  ProcessOptions process;
  int frames = 24;
  float orbit_deg = 360.0f;
  std::string method = "exact";
  bool compare = false;
  std::vector<std::string> methods;  // --compare: added to eq2 and eq3
  std::string range, shard;
  int shard_count = 0;  // --shard auto
  bool assemble = false;
  std::string gif, mp4;
  double fps = 12.0;
  std::string output;
  bool quiet = false;
};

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

// --assemble: the GIF/MP4 of the frames already in the folder; nothing is loaded or rendered.
// The frame count is the folder's manifest (written by the runs that rendered the frames).
void run_assembly(const TurntableCommand& options, bool frames_given,
                  const std::optional<fs::path>& ffmpeg) {
  if (options.gif.empty() && options.mp4.empty())
    throw InputError("--assemble: give --gif FILE and/or --mp4 FILE");
  if (!options.range.empty() || !options.shard.empty())
    throw InputError("--assemble builds from every frame: --range and --shard do not apply");
  const fs::path folder = options.output;
  if (!fs::is_directory(folder))
    throw InputError("--assemble -o " + options.output + ": no such folder of frames");
  const std::optional<int> frame_count = read_manifest(folder);
  if (!frame_count)
    throw InputError("--assemble -o " + options.output + ": no " + manifest_path(folder).string() +
                     " (written by skinray turntable when it renders into the folder)");
  if (frames_given) check_manifest(folder, options.frames);
  check_assembly_path(options.gif, folder);
  check_assembly_path(options.mp4, folder);
  assemble_frames({.folder = folder,
                   .frame_count = *frame_count,
                   .gif = options.gif,
                   .mp4 = options.mp4,
                   .ffmpeg = ffmpeg,
                   .fps = options.fps});
}

void run_turntable(const TurntableCommand& options, bool frames_given) {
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
  if (options.assemble) return run_assembly(options, frames_given, ffmpeg);
  TurntableJob job;
  job.compare = options.compare;
  job.skinning = options.character.skinning();
  if (options.compare)
    job.compared = compared_methods(options.methods, job.skinning);
  else
    job.method = method_for_skinning(options.method, "--method", job.skinning);
  job.frames = select_frames({.frame_count = options.frames,
                              .range = options.range,
                              .shard = options.shard,
                              .shard_count = options.shard_count,
                              .environment = shard_index_environment()});
  const fs::path folder = options.output;
  check_manifest(folder, options.frames);
  check_assembly_path(options.gif, folder);
  check_assembly_path(options.mp4, folder);
  const auto threads = limit_threads(options.process.threads);
  // One frame traced while the last one is written; the finished frames that wait for the
  // writer (render_turntable) keep within what the limit leaves.
  const int panels = options.compare ? compare_panel_count(job.compared) : 1;
  const Study study({.character = options.character,
                     .settings = options.settings,
                     .panels = 2 * panels,
                     .error_panels = options.compare ? int(job.compared.size()) : 0,
                     .max_memory_bytes = options.process.max_memory_bytes(),
                     .still = false,
                     .on_loaded = load_warning_printer(options.quiet)});
  job.max_unwritten_bytes = std::min(job.max_unwritten_bytes, study.spare_memory_bytes());
  const LoadedCharacter& loaded = study.loaded();
  job.prepared = &study.prepared();
  job.animation = loaded.animation;
  job.settings = options.settings;
  job.motion = turntable_motion(loaded, options.character.time.has_value(), options.frames,
                                options.settings.framing.azimuth_deg, options.orbit_deg);
  job.title = loaded.label + ", animation " + loaded.animation_label + study.missing_normals_note();
  if (job.skinning != SkinningModel::kLinearBlend)
    job.title += ", " + std::string(skinning_description(job.skinning));
  job.folder = folder;
  // Complete frames are skipped (read only: the folder may not exist yet); with frames left the
  // framing refuses a character that cannot be traced, before the folder is made.
  const int selected = static_cast<int>(job.frames.size());
  job.frames = frames_to_render(folder, job.frames);
  const int skipped = selected - static_cast<int>(job.frames.size());
  if (!job.frames.empty()) job.framing = turntable_framing(job);

  // Everything is checked: only now is the folder made (a failed run leaves nothing behind).
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (!fs::is_directory(folder))
    throw InputError(options.output + ": cannot create the output folder" +
                     (ec ? ": " + ec.message() : std::string()));
  // Before any write there (which would remove them silently): the leftovers, listed.
  const LeftoverTemps leftovers = remove_leftover_temps(folder);
  if (!leftovers.removed.empty())
    std::fprintf(stderr, "removed %zu temporary file(s) of killed runs on this host\n",
                 leftovers.removed.size());
  for (const fs::path& path : leftovers.ignored)
    std::fprintf(stderr, "ignored %s (another host's or a running process's temporary file)\n",
                 path.c_str());
  // Another run may have written it since the check above: compared again, or put in place only
  // where there is still none (write_manifest compares when it loses that race).
  if (read_manifest(folder))
    check_manifest(folder, options.frames);
  else
    write_manifest(folder, options.frames, load_warnings(loaded.character));

  std::vector<std::size_t> palette_sizes;
  for (const auto& bones :
       sample_frame_pose(loaded.character, loaded.animation, job.motion.time(0)).part_bones)
    palette_sizes.push_back(bones.size());
  std::printf("%s\n", kernel_report(study.device(), palette_sizes).c_str());
  std::fflush(stdout);  // a job's log shows it before the frames' progress
  TurntableProgress progress(static_cast<int>(job.frames.size()), ::isatty(2) == 1);
  job.on_frame_written = [&progress](int) { progress.frame_done(); };
  const TurntableResult result = render_turntable(study.device(), job);
  progress.finish();
  std::printf("%s\n",
              turntable_summary(result.rendered, skipped, result.times, wall.seconds()).c_str());
  if (result.rendered > 0) {
    std::printf("panels %dx%d%s", result.width, result.height,
                options.settings.auto_size ? " (automatic)" : "");
    if (options.compare)
      std::printf(", error scale 0 to %g deg%s", result.error_max_deg,
                  options.settings.auto_error_max ? " (automatic)" : "");
    std::printf(", skinning %s\n", std::string(skinning_name(job.skinning)).c_str());
  }

  if (options.gif.empty() && options.mp4.empty()) return;
  assemble_frames({.folder = folder,
                   .frame_count = options.frames,
                   .gif = options.gif,
                   .mp4 = options.mp4,
                   .ffmpeg = ffmpeg,
                   .fps = options.fps});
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
  add_quiet_flag(*command, options->quiet);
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
      ->check(CLI::Range(-1e6, 1e6))
      ->capture_default_str();
  CLI::Option* method = command->add_option("--method", options->method, method_choices_text())
                            ->capture_default_str();
  CLI::Option* compare = command->add_flag(
      "--compare", options->compare,
      "each frame is the comparison layout (exact, the --methods, their error views)");
  compare->excludes(method);
  command
      ->add_option("--methods", options->methods,
                   "with --compare: more methods after " + compared_list() +
                       ", comma-separated: " + addable_list())
      ->delimiter(',')
      ->needs(compare);
  command->add_option("--range", options->range,
                      "render frames A-B only (inclusive, 0-based), e.g. 0-11");
  command->add_option("--shard", options->shard,
                      "render frames whose index modulo N is K, e.g. 1/4 (job arrays); auto: K "
                      "from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX, N from --shard-count");
  command
      ->add_option("--shard-count", options->shard_count,
                   "with --shard auto: N, the number of shards")
      ->check(CLI::Range(1, 100000));
  command->add_flag("--assemble", options->assemble,
                    "only build --gif/--mp4 from the frames already in -o DIR (its "
                    "turntable.json gives the frame count); renders nothing, loads no model");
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
  add_render_options(*command, options->settings, options->process);
  command->callback(
      [options, command] { run_turntable(*options, command->count("--frames") > 0); });
}

}  // namespace skinray::cli
