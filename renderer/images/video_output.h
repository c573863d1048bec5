// Frames into one animation file: an animated GIF (giflib, encoded in memory) or an H.264
// MP4 (ffmpeg, when installed). Both are written whole or not at all (AtomicOutput).
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string_view>

namespace skinray {

// `frames` as an animated GIF at `fps`, looping forever. Throws InputError when a frame is
// missing or unreadable (naming it), frames differ in size, or the GIF cannot be written.
void write_gif(std::span<const std::filesystem::path> frames, const std::filesystem::path& gif,
               double fps);

// The first executable called `name` on `path_env` (a $PATH value), if any.
std::optional<std::filesystem::path> find_on_path(std::string_view name, const char* path_env);

// An H.264 MP4 of `folder`/frame_%04d.png (frames 0..frame_count-1) made by `ffmpeg`. Throws
// InputError when ffmpeg fails (with its exit status).
void write_mp4(const std::filesystem::path& ffmpeg, const std::filesystem::path& folder,
               int frame_count, double fps, const std::filesystem::path& mp4);

}  // namespace skinray
