#include "renderer/images/video_output.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gif_lib.h>

#include "renderer/images/image_library.h"
#include "renderer/images/palette_dither.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"

extern char** environ;

namespace skinray {

namespace fs = std::filesystem;

namespace {

// One frame as 8-bit RGB planes, as giflib's quantizer takes them.
struct RgbPlanes {
  int width = 0, height = 0;
  std::vector<GifByteType> r, g, b;
};

RgbPlanes read_frame(const fs::path& path) {
  StoredImage frame;
  try {
    frame = image_library().read(path.string());
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (a frame for the GIF)");
  }
  // Only RGB: grey is widened, alpha dropped; values back to the 8-bit codes they were.
  const int nchannels = frame.channels;
  const std::size_t count = static_cast<std::size_t>(frame.width) * frame.height;
  RgbPlanes planes{frame.width, frame.height, std::vector<GifByteType>(count),
                   std::vector<GifByteType>(count), std::vector<GifByteType>(count)};
  const auto code = [&](std::size_t i) { return GifByteType(stored_to_code(frame.values[i])); };
  const int g = nchannels >= 3 ? 1 : 0, b = nchannels >= 3 ? 2 : 0;
  for (std::size_t p = 0; p < count; ++p) {
    planes.r[p] = code(p * nchannels);
    planes.g[p] = code(p * nchannels + g);
    planes.b[p] = code(p * nchannels + b);
  }
  return planes;
}

// giflib's output callback: the encoded bytes go to memory, and are written (checked) from there.
int append_bytes(GifFileType* file, const GifByteType* data, int length) {
  auto* bytes = static_cast<std::vector<unsigned char>*>(file->UserData);
  bytes->insert(bytes->end(), data, data + length);
  return length;
}

}  // namespace

void write_gif(std::span<const fs::path> frames, const fs::path& gif, double fps) {
  if (frames.empty()) throw InputError(gif.string() + ": no frames for the GIF");
  if (!(fps > 0.0 && fps <= 100.0))
    throw InputError(gif.string() + ": frame rate " + std::to_string(fps) +
                     " is not in (0, 100] (GIF delays are whole hundredths of a second)");
  AtomicOutput output(gif);
  // giflib rather than OpenImageIO's GIF writer: OIIO's reports no error when the disk fills
  // and spends about half a second per megapixel choosing palettes; giflib's median-cut
  // quantizer (GifQuantizeBuffer) makes each frame's palette in milliseconds.
  std::vector<unsigned char> bytes;
  int error = 0;
  GifFileType* file = EGifOpen(&bytes, append_bytes, &error);
  if (!file) throw InputError(gif.string() + ": cannot write GIF: " + GifErrorString(error));
  const auto fail = [&](const std::string& what) {
    const std::string message = GifErrorString(file->Error);
    EGifCloseFile(file, &error);
    throw InputError(gif.string() + ": cannot write GIF " + what + ": " + message);
  };
  // GIF stores delays in hundredths of a second.
  const int delay = std::max(1, static_cast<int>(std::lround(100.0 / fps)));
  int width = 0, height = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    RgbPlanes frame;
    try {
      frame = read_frame(frames[i]);
    } catch (...) {
      EGifCloseFile(file, &error);
      throw;
    }
    if (i == 0) {
      width = frame.width, height = frame.height;
      if (width > 65535 || height > 65535) {  // a GIF's sizes are 16-bit
        EGifCloseFile(file, &error);
        throw InputError(frames[i].string() + " is " + std::to_string(width) + "x" +
                         std::to_string(height) +
                         ": a GIF holds at most 65535 pixels a side (make the frames smaller)");
      }
      EGifSetGifVersion(file, true);  // GIF89a: delays and looping
      if (EGifPutScreenDesc(file, width, height, 8, 0, nullptr) == GIF_ERROR) fail("header");
      // The NETSCAPE2.0 application extension: loop forever.
      const GifByteType loop[3] = {1, 0, 0};
      if (EGifPutExtensionLeader(file, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
          EGifPutExtensionBlock(file, 11, "NETSCAPE2.0") == GIF_ERROR ||
          EGifPutExtensionBlock(file, 3, loop) == GIF_ERROR ||
          EGifPutExtensionTrailer(file) == GIF_ERROR)
        fail("header");
    } else if (frame.width != width || frame.height != height) {
      EGifCloseFile(file, &error);
      throw InputError(frames[i].string() + " is " + std::to_string(frame.width) + "x" +
                       std::to_string(frame.height) + " but " + frames[0].string() + " is " +
                       std::to_string(width) + "x" + std::to_string(height) +
                       ": frames of different renders cannot make one GIF (remove the folder "
                       "and render again)");
    }
    int colors = 256;
    std::unique_ptr<ColorMapObject, void (*)(ColorMapObject*)> palette(
        GifMakeMapObject(256, nullptr), GifFreeMapObject);
    std::vector<GifByteType> indices(frame.r.size());
    if (!palette || GifQuantizeBuffer(width, height, &colors, frame.r.data(), frame.g.data(),
                                      frame.b.data(), indices.data(), palette->Colors) == GIF_ERROR)
      fail("frame " + std::to_string(i) + " palette");
    // giflib's boxes (median cut), but not its colours nor its indices: it gives each pixel the
    // entry of its 5-bit cell, so smooth shading bands in steps of 8 codes. The entries move to
    // their pixels' means (pixel_means: a flat background gets its own colour exactly), and the
    // pixels are dithered onto them. Error diffusion rather than ordered dithering: a
    // median-cut palette is irregular, and only error diffusion keeps local means on any
    // palette (an ordered pattern's spread would have to match the local spacing of the
    // entries). Its known fault, "boiling" where a static image changes pattern from frame to
    // frame, hardly arises in a turntable: the camera orbits, so the character's pixels change
    // every frame anyway (as does the palette, made per frame), and the static background is
    // one flat colour with an entry of its own, so it has no error to diffuse.
    std::array<Rgb8, 256> giflib_entries;
    for (int c = 0; c < 256; ++c)
      giflib_entries[c] = {palette->Colors[c].Red, palette->Colors[c].Green,
                           palette->Colors[c].Blue};
    const std::vector<Rgb8> entries =
        pixel_means(frame.r, frame.g, frame.b, indices, giflib_entries);
    for (int c = 0; c < 256; ++c)
      palette->Colors[c] = {entries[c][0], entries[c][1], entries[c][2]};
    indices = dither_to_palette(frame.r, frame.g, frame.b, width, height, entries);
    GraphicsControlBlock control{};
    control.DisposalMode = DISPOSE_DO_NOT;
    control.DelayTime = delay;
    control.TransparentColor = NO_TRANSPARENT_COLOR;
    GifByteType extension[4];
    const std::size_t extension_length = EGifGCBToExtension(&control, extension);
    if (EGifPutExtension(file, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(extension_length),
                         extension) == GIF_ERROR ||
        EGifPutImageDesc(file, 0, 0, width, height, false, palette.get()) == GIF_ERROR)
      fail("frame " + std::to_string(i));
    for (int y = 0; y < height; ++y)
      if (EGifPutLine(file, indices.data() + static_cast<std::size_t>(y) * width, width) ==
          GIF_ERROR)
        fail("frame " + std::to_string(i));
  }
  if (EGifCloseFile(file, &error) == GIF_ERROR)
    throw InputError(gif.string() + ": cannot write GIF: " + GifErrorString(error));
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
  const std::string temp = output.writer_path().string();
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
  // ffmpeg gets no blocked signals (the command line blocks SIGINT, SIGTERM and SIGHUP in its
  // threads to take them on one), so that Ctrl-C stops it too; what was ignored stays ignored.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  const int spawned = posix_spawn(&pid, ffmpeg.c_str(), nullptr, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0) throw InputError(mp4.string() + ": cannot run " + ffmpeg.string());
  output.set_writer_process(pid);  // a signal that ends skinray ends ffmpeg first
  int status = 0;
  pid_t waited = -1;
  while ((waited = ::waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  // Not knowing how ffmpeg ended (SIGCHLD ignored by whoever started us) is not success.
  if (waited != pid)
    throw InputError(mp4.string() +
                     ": cannot tell whether ffmpeg succeeded: " + std::strerror(errno));
  output.set_writer_process(0);  // ended
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(mp4.string() + ": ffmpeg failed (" +
                     (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                        : std::string("killed by a signal")) +
                     ")");
  output.commit();
}

}  // namespace skinray
