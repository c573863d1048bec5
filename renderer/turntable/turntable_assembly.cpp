#include "renderer/turntable/turntable_assembly.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "renderer/images/video_output.h"
#include "renderer/turntable/turntable.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"

namespace skinray {

namespace fs = std::filesystem;

fs::path manifest_path(const fs::path& folder) {
  return folder / "turntable.json";
}

std::optional<int> read_manifest(const fs::path& folder) {
  const fs::path path = manifest_path(folder);
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, false);
  if (!in || doc.is_discarded() || !doc.is_object() || !doc.contains("frames") ||
      !doc["frames"].is_number_integer() || doc["frames"].get<long long>() < 1)
    throw InputError(path.string() +
                     ": not a turntable manifest ({\"frames\": N} written by skinray turntable)");
  return doc["frames"].get<int>();
}

void check_manifest(const fs::path& folder, int frame_count) {
  const std::optional<int> recorded = read_manifest(folder);
  if (recorded && *recorded != frame_count)
    throw InputError(folder.string() + " holds a turntable of " + std::to_string(*recorded) +
                     " frames (" + manifest_path(folder).string() + "), not --frames " +
                     std::to_string(frame_count) +
                     ": give the same --frames to every part, or use another folder");
}

void write_manifest(const fs::path& folder, int frame_count,
                    std::span<const std::string> warnings) {
  nlohmann::ordered_json doc;
  doc["frames"] = frame_count;
  doc["warnings"] = std::vector<std::string>(warnings.begin(), warnings.end());
  const std::string text = doc.dump() + "\n";
  // Put in place only where there is none (link, never replace): of two turntables started
  // together in one folder exactly one writes it, and the other compares with what it finds.
  AtomicOutput output(manifest_path(folder));
  output.write(bytes_of(text));
  if (!output.commit_if_absent()) check_manifest(folder, frame_count);
}

std::string missing_frames_text(const fs::path& folder, int frame_count) {
  std::vector<int> all(frame_count);
  for (int k = 0; k < frame_count; ++k) all[k] = k;
  const std::vector<int> missing = frames_to_render(folder, all);
  std::string text;
  for (std::size_t i = 0; i < missing.size() && i < 10; ++i)
    text += (i ? ", " : "") + std::to_string(missing[i]);
  if (missing.size() > 10) text += ", ... (" + std::to_string(missing.size()) + " in all)";
  return text;
}

void assemble_frames(const Assembly& assembly) {
  const std::string missing = missing_frames_text(assembly.folder, assembly.frame_count);
  if (!missing.empty())
    throw InputError(assembly.folder.string() + ": cannot assemble " +
                     (assembly.gif.empty() ? "--mp4" : "--gif") + ": frames " + missing +
                     " are not rendered yet (render the other --range or --shard parts first)");
  if (!assembly.gif.empty()) {
    std::vector<fs::path> paths;
    for (int k = 0; k < assembly.frame_count; ++k) paths.push_back(frame_path(assembly.folder, k));
    write_gif(paths, assembly.gif, assembly.fps);
    std::printf("wrote %s (%d frames at %g fps)\n", assembly.gif.c_str(), assembly.frame_count,
                assembly.fps);
  }
  if (!assembly.mp4.empty()) {
    write_mp4(*assembly.ffmpeg, assembly.folder, assembly.frame_count, assembly.fps, assembly.mp4);
    std::printf("wrote %s (%d frames at %g fps, ffmpeg %s)\n", assembly.mp4.c_str(),
                assembly.frame_count, assembly.fps, assembly.ffmpeg->c_str());
  }
}

}  // namespace skinray
