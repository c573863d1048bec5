#include "renderer/turntable.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <future>
#include <limits>
#include <memory>

#include <OpenImageIO/imageio.h>

#include "renderer/atomic_file.h"
#include "renderer/compare_still.h"
#include "renderer/image_output.h"
#include "renderer/ray_scene.h"
#include "skinning/character.h"

extern char** environ;

namespace skinray {

namespace fs = std::filesystem;

namespace {

// A whole non-negative decimal integer, or nullopt.
std::optional<int> parse_count(std::string_view text) {
  int value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < 0) return std::nullopt;
  return value;
}

}  // namespace

std::vector<int> select_frames(const FrameSelection& selection) {
  const int n = selection.frame_count;
  if (n < 1) throw InputError("--frames " + std::to_string(n) + ": need at least one frame");
  int first = 0, last = n - 1;
  if (!selection.range.empty()) {
    const std::string& text = selection.range;
    const std::size_t dash = text.find('-');
    const std::optional<int> a = dash == std::string::npos
                                     ? std::nullopt
                                     : parse_count(std::string_view(text).substr(0, dash));
    const std::optional<int> b = dash == std::string::npos
                                     ? std::nullopt
                                     : parse_count(std::string_view(text).substr(dash + 1));
    if (!a || !b)
      throw InputError("--range '" + text + "': expected A-B, two frame numbers such as 0-11");
    if (*a > *b) throw InputError("--range " + text + ": the first frame is after the last");
    if (*b >= n)
      throw InputError("--range " + text + ": frame " + std::to_string(*b) +
                       " is past the last frame " + std::to_string(n - 1) + " (--frames " +
                       std::to_string(n) + ")");
    first = *a, last = *b;
  }
  int shard_index = 0, shard_count = 1;
  if (!selection.shard.empty()) {
    const std::string& text = selection.shard;
    const std::size_t slash = text.find('/');
    const std::optional<int> k = slash == std::string::npos
                                     ? std::nullopt
                                     : parse_count(std::string_view(text).substr(0, slash));
    const std::optional<int> count = slash == std::string::npos
                                         ? std::nullopt
                                         : parse_count(std::string_view(text).substr(slash + 1));
    if (!k || !count || *count < 1)
      throw InputError("--shard '" + text + "': expected K/N with N >= 1, such as 0/4");
    if (*k >= *count)
      throw InputError("--shard " + text + ": K must be below N (shards 0/" +
                       std::to_string(*count) + " .. " + std::to_string(*count - 1) + "/" +
                       std::to_string(*count) + ")");
    shard_index = *k, shard_count = *count;
  }
  std::vector<int> frames;
  for (int f = first; f <= last; ++f)
    if (f % shard_count == shard_index) frames.push_back(f);
  return frames;
}

std::string frame_file_name(int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.png", frame);
  return name;
}

fs::path frame_path(const fs::path& folder, int frame) {
  return folder / frame_file_name(frame);
}

std::vector<int> frames_to_render(const fs::path& folder, std::span<const int> frames) {
  std::vector<int> missing;
  for (int f : frames) {
    std::error_code ec;
    if (!fs::is_regular_file(frame_path(folder, f), ec)) missing.push_back(f);
  }
  return missing;
}

double TurntableMotion::time(int frame) const {
  if (hold_time) return *hold_time;
  return start_time + (end_time - start_time) * frame / frame_count;
}

float TurntableMotion::azimuth_deg(int frame) const {
  return azimuth0_deg + orbit_deg * static_cast<float>(frame) / static_cast<float>(frame_count);
}

Box animation_bounds(const PreparedCharacter& prepared, int animation,
                     std::span<const double> times) {
  Box box{glm::vec3(std::numeric_limits<float>::max()),
          glm::vec3(std::numeric_limits<float>::lowest())};
  for (double t : times) {
    const FramePose pose = sample_frame_pose(*prepared.character, animation, t);
    const PosedCharacter posed = pose_character(prepared, pose, {});
    box.lo = glm::min(box.lo, posed.bounds_min);
    box.hi = glm::max(box.hi, posed.bounds_max);
  }
  if (times.empty()) box = Box{};
  return box;
}

std::vector<FrameView> turntable_views(const Box& box, const TurntableMotion& motion,
                                       const RenderSettings& settings) {
  std::vector<FrameView> views;
  const glm::vec3 center = 0.5f * (box.lo + box.hi);
  float distance = 0.0f;
  for (int k = 0; k < motion.frame_count; ++k) {
    RenderSettings frame_settings = settings;
    frame_settings.framing.azimuth_deg = motion.azimuth_deg(k);
    views.push_back(make_frame_view(box.lo, box.hi, frame_settings));
    distance = std::max(distance, glm::length(views.back().camera.position - center));
  }
  // Moving a camera back along its axis keeps what it saw inside its view.
  for (FrameView& view : views) view.camera.position = center - distance * view.camera.forward;
  return views;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string frame_title(const TurntableJob& job, int frame) {
  char suffix[96];
  std::snprintf(suffix, sizeof suffix, "t = %.3f s, frame %d of %d", job.motion.time(frame),
                frame + 1, job.motion.frame_count);
  return job.title.empty() ? std::string(suffix) : job.title + ", " + suffix;
}

}  // namespace

TurntableResult render_turntable(const EmbreeDevice& device, const TurntableJob& job,
                                 TurntableProgress* progress) {
  TurntableResult result;
  if (job.frames.empty()) return result;
  const PreparedCharacter& prepared = *job.prepared;
  const int n = job.motion.frame_count;

  std::vector<double> all_times(n);
  for (int k = 0; k < n; ++k) all_times[k] = job.motion.time(k);
  auto start = Clock::now();
  const Box box = animation_bounds(prepared, job.animation, all_times);
  const std::vector<FrameView> views = turntable_views(box, job.motion, job.settings);
  result.times.posing += seconds_since(start);

  std::vector<NormalMethod> methods;
  if (job.compare) {
    methods.push_back(NormalMethod::kExact);
    for (NormalMethod m : job.compared)
      if (m != NormalMethod::kExact) methods.push_back(m);
  } else {
    methods.push_back(job.method);
  }

  std::unique_ptr<RayScene> scene;
  FrameHits hits;
  std::future<void> writer;
  auto finish_write = [&] {
    if (!writer.valid()) return;
    writer.get();  // rethrows a write error
    ++result.rendered;
    if (progress) progress->frame_done();
  };
  for (int frame : job.frames) {
    start = Clock::now();
    const FramePose pose =
        sample_frame_pose(*prepared.character, job.animation, job.motion.time(frame));
    const PosedCharacter posed = pose_character(prepared, pose, methods);
    result.times.posing += seconds_since(start);

    start = Clock::now();
    if (!scene)
      scene = std::make_unique<RayScene>(device, prepared, posed, RaySceneOptions{.dynamic = true});
    else
      scene->update(posed, RayScene::Update::kRefit);
    result.times.bvh += seconds_since(start);

    start = Clock::now();
    const FrameView& view = views[frame];
    Image image;
    if (job.compare) {
      CompareStill still = render_compare_still(*scene, posed, view, job.compared,
                                                frame_title(job, frame), job.settings);
      image = std::move(still.layout.image);
    } else {
      trace_frame(*scene, view, job.settings, hits);  // reuses the buffers of the last frame
      image = shade_method(hits, *scene, posed, view, job.method, job.settings);
    }
    result.times.tracing += seconds_since(start);

    // The PNG is encoded on another thread while the next frame is posed and traced.
    finish_write();
    writer = std::async(std::launch::async,
                        [&result, image = std::move(image), path = frame_path(job.folder, frame)] {
                          const auto write_start = Clock::now();
                          write_image(image, path);
                          result.times.writing += seconds_since(write_start);
                        });
  }
  finish_write();
  return result;
}

FrameTimes& FrameTimes::operator+=(const FrameTimes& other) {
  posing += other.posing;
  bvh += other.bvh;
  tracing += other.tracing;
  writing += other.writing;
  return *this;
}

TurntableProgress::TurntableProgress(int frames_to_render, bool enabled)
    : total_(frames_to_render), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}

void TurntableProgress::frame_done() {
  ++done_;
  if (!enabled_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double left = elapsed / done_ * (total_ - done_);
  std::fprintf(stderr, "\rframe %d of %d, %.1f s elapsed, about %.1f s left   ", done_, total_,
               elapsed, left);
  std::fflush(stderr);
}

void TurntableProgress::finish() {
  if (enabled_ && done_ > 0) std::fputc('\n', stderr);
}

std::string turntable_summary(int rendered, int skipped, const FrameTimes& total,
                              double wall_seconds) {
  char line[256];
  const double per = rendered > 0 ? 1.0 / rendered : 0.0;
  std::snprintf(line, sizeof line,
                "rendered %d frame%s (%d already complete, skipped) in %.2f s: %.3f s/frame "
                "(posing %.3f, BVH %.3f, tracing %.3f, writing %.3f)",
                rendered, rendered == 1 ? "" : "s", skipped, wall_seconds, wall_seconds * per,
                total.posing * per, total.bvh * per, total.tracing * per, total.writing * per);
  return line;
}

void write_gif(std::span<const fs::path> frames, const fs::path& gif, double fps) {
  if (frames.empty()) throw InputError(gif.string() + ": no frames for the GIF");
  if (!(fps > 0.0 && fps <= 100.0))
    throw InputError("--fps must be in (0, 100] (GIF delays are whole hundredths of a second)");
  AtomicOutput output(gif);
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(output.temp_path().string());
  if (!out) throw InputError(gif.string() + ": cannot write GIF: " + OIIO::geterror());
  // GIF stores delays in hundredths of a second: FramesPerSecond as the rational 100/delay.
  const int delay = std::max(1, static_cast<int>(std::lround(100.0 / fps)));
  const int frames_per_second[2] = {100, delay};
  int width = 0, height = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // ImageInput rather than ImageBuf(name): no ImageCache copy of a frame rewritten since.
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(frames[i].string());
    if (!in)
      throw InputError(frames[i].string() + ": cannot read frame for the GIF: " + OIIO::geterror());
    const OIIO::ImageSpec& frame = in->spec();
    if (i == 0) {
      width = frame.width, height = frame.height;
    } else if (frame.width != width || frame.height != height) {
      throw InputError(frames[i].string() + " is " + std::to_string(frame.width) + "x" +
                       std::to_string(frame.height) + " but " + frames[0].string() + " is " +
                       std::to_string(width) + "x" + std::to_string(height) +
                       ": frames of different renders cannot make one GIF (remove the folder "
                       "and render again)");
    }
    OIIO::ImageSpec spec(frame.width, frame.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("FramesPerSecond", OIIO::TypeRational, frames_per_second);
    spec.attribute("oiio:Movie", 1);
    spec.attribute("oiio:LoopCount", 0);  // forever
    const bool opened =
        i == 0 ? out->open(output.temp_path().string(), spec)
               : out->open(output.temp_path().string(), spec, OIIO::ImageOutput::AppendSubimage);
    if (!opened)
      throw InputError(gif.string() + ": cannot write GIF frame " + std::to_string(i) + ": " +
                       out->geterror());
    // Only RGB: grey is widened, alpha dropped.
    const int nchannels = frame.nchannels;
    std::vector<unsigned char> file_pixels(static_cast<std::size_t>(spec.width) * spec.height *
                                           nchannels);
    if (!in->read_image(0, 0, 0, nchannels, OIIO::TypeDesc::UINT8, file_pixels.data()))
      throw InputError(frames[i].string() + ": cannot read frame for the GIF: " + in->geterror());
    std::vector<unsigned char> pixels(static_cast<std::size_t>(spec.width) * spec.height * 3);
    for (std::size_t p = 0; p < pixels.size() / 3; ++p)
      for (int c = 0; c < 3; ++c)
        pixels[3 * p + c] = file_pixels[p * nchannels + (nchannels >= 3 ? c : 0)];
    if (!out->write_image(OIIO::TypeDesc::UINT8, pixels.data()))
      throw InputError(gif.string() + ": cannot write GIF frame " + std::to_string(i) + ": " +
                       out->geterror());
  }
  if (!out->close()) throw InputError(gif.string() + ": cannot write GIF: " + out->geterror());
  output.commit();
}

std::optional<fs::path> find_on_path(std::string_view name, const char* path_env) {
  if (!path_env) return std::nullopt;
  std::string_view rest(path_env);
  while (true) {
    const std::size_t colon = rest.find(':');
    const std::string_view dir = rest.substr(0, colon);
    const fs::path candidate = fs::path(dir.empty() ? "." : std::string(dir)) / std::string(name);
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
    if (colon == std::string_view::npos) return std::nullopt;
    rest.remove_prefix(colon + 1);
  }
}

void write_mp4(const fs::path& ffmpeg, const fs::path& folder, int frame_count, double fps,
               const fs::path& mp4) {
  AtomicOutput output(mp4);
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps);
  const std::string pattern = (folder / "frame_%04d.png").string();
  const std::string count = std::to_string(frame_count);
  const std::string temp = output.temp_path().string();
  // Even width and height for yuv420p; yuv420p so that ordinary players accept the file.
  std::vector<std::string> args = {ffmpeg.string(),
                                   "-hide_banner",
                                   "-loglevel",
                                   "error",
                                   "-y",
                                   "-framerate",
                                   rate,
                                   "-start_number",
                                   "0",
                                   "-i",
                                   pattern,
                                   "-frames:v",
                                   count,
                                   "-vf",
                                   "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",
                                   "libx264",
                                   "-pix_fmt",
                                   "yuv420p",
                                   "-f",
                                   "mp4",
                                   temp};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, ffmpeg.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw InputError(mp4.string() + ": cannot run " + ffmpeg.string());
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(mp4.string() + ": ffmpeg failed (" +
                     (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                        : std::string("killed by a signal")) +
                     ")");
  output.commit();
}

}  // namespace skinray
