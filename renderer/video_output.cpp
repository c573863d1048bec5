#include "renderer/video_output.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "scenes/atomic_file.h"
#include "skinning/input_error.h"

extern char** environ;

namespace skinray {

namespace fs = std::filesystem;

void write_gif(std::span<const fs::path> frames, const fs::path& gif, double fps) {
  if (frames.empty()) throw InputError(gif.string() + ": no frames for the GIF");
  if (!(fps > 0.0 && fps <= 100.0))
    throw InputError(gif.string() + ": frame rate " + std::to_string(fps) +
                     " is not in (0, 100] (GIF delays are whole hundredths of a second)");
  AtomicOutput output(gif);
  // Encoded in memory: OpenImageIO's GIF writer reports no error when the disk fills.
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(gif.string(), &proxy);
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
    const bool opened = i == 0 ? out->open(gif.string(), spec)
                               : out->open(gif.string(), spec, OIIO::ImageOutput::AppendSubimage);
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
  output.write(bytes);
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
                                   "-nostdin",  // never read (or stop on) our standard input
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
  pid_t waited = -1;
  while ((waited = ::waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  // Not knowing how ffmpeg ended (SIGCHLD ignored by whoever started us) is not success.
  if (waited != pid)
    throw InputError(mp4.string() +
                     ": cannot tell whether ffmpeg succeeded: " + std::strerror(errno));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(mp4.string() + ": ffmpeg failed (" +
                     (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                        : std::string("killed by a signal")) +
                     ")");
  output.commit();
}

}  // namespace skinray
