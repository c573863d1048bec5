// The turntable's frame folder as a whole: its manifest (how many frames the turntable has, so
// that a later job can assemble it without repeating the options) and the assembly of its
// frames into a GIF or an MP4 (turntable --gif/--mp4, and turntable --assemble after a job
// array).
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>

namespace skinray {

// DIR/turntable.json: {"frames": N}.
std::filesystem::path manifest_path(const std::filesystem::path& folder);

// The frame count the manifest in `folder` records, or nullopt when there is none. Throws
// InputError for a manifest that cannot be read or is not one.
std::optional<int> read_manifest(const std::filesystem::path& folder);

// Throws InputError when `folder` already holds a manifest of another frame count: its frames
// belong to another turntable (every shard of one turntable must give the same --frames).
void check_manifest(const std::filesystem::path& folder, int frame_count);

// Writes the manifest atomically, where there is none yet: if another run wrote one first, that
// one stays and is compared (check_manifest: InputError for another frame count), so of two
// turntables of different --frames started together in one folder exactly one goes on. A rerun
// finds it there and does not write it again (a full disk then fails only what needs room).
// `warnings`: the character's load warnings (load_warnings), listed as "warnings".
void write_manifest(const std::filesystem::path& folder, int frame_count,
                    std::span<const std::string> warnings = {});

struct Assembly {
  std::filesystem::path folder;
  int frame_count = 0;
  std::string gif, mp4;                         // empty: not wanted
  std::optional<std::filesystem::path> ffmpeg;  // required for mp4
  double fps = 12.0;
};

// The frames of `frame_count` not yet complete in `folder`, as "0, 3, 7" (the first ten, then
// the count).
std::string missing_frames_text(const std::filesystem::path& folder, int frame_count);

// Builds the GIF and/or the MP4 from frames 0..frame_count-1 of `folder`, printing a line for
// each. Throws InputError listing the missing frames when any is not rendered yet.
void assemble_frames(const Assembly& assembly);

}  // namespace skinray
