#include "renderer/cli/output_names.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <span>
#include <stdexcept>

#include "renderer/images/image_library.h"
#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"

namespace skinray::cli {

namespace {

struct FormatFacts {
  OutputFormat format;
  std::string_view description;                // "writes an image"
  std::array<std::string_view, 6> extensions;  // the first is the usual one; "" ends the list
  std::string_view named;                      // how a message lists them
};

constexpr std::array<FormatFacts, 6> kFormats = {{
    {OutputFormat::kImage,
     "an image",
     {".png", ".exr", ".tif", ".tiff", ".jpg", ".jpeg"},
     ".png, .exr, .tif or .jpg"},
    {OutputFormat::kMesh, "a mesh", {".ply", ".obj"}, ".ply or .obj"},
    {OutputFormat::kGif, "a GIF", {".gif"}, ".gif"},
    {OutputFormat::kMp4, "an MP4 video", {".mp4"}, ".mp4"},
    {OutputFormat::kChart, "a chart", {".svg", ".png"}, ".svg or .png"},
    {OutputFormat::kJunit, "a JUnit XML report", {".xml"}, ".xml"},
}};

const FormatFacts& facts_of(OutputFormat format) {
  for (const FormatFacts& facts : kFormats)
    if (facts.format == format) return facts;
  throw std::logic_error("check_output_name: a format without facts");
}

// Every file output of the commands, by its long option name.
struct OutputOption {
  std::string_view command, option, shown;  // shown: how messages name it
  OutputFormat format;
};
constexpr std::array<OutputOption, 7> kOutputOptions = {{
    {"render", "--output", "-o", OutputFormat::kImage},
    {"compare", "--output", "-o", OutputFormat::kImage},
    {"pose", "--out", "--out", OutputFormat::kMesh},
    {"turntable", "--gif", "--gif", OutputFormat::kGif},
    {"turntable", "--mp4", "--mp4", OutputFormat::kMp4},
    {"stats", "--plot", "--plot", OutputFormat::kChart},
    {"check", "--junit", "--junit", OutputFormat::kJunit},
}};

}  // namespace

void check_output_name(std::string_view command, std::string_view option, const std::string& path,
                       OutputFormat format) {
  const FormatFacts& facts = facts_of(format);
  const std::string shown = std::string(option) + " " + printable(path);
  std::error_code ec;
  if (path.ends_with('/') || std::filesystem::is_directory(path, ec)) {
    std::string folder = path;
    while (folder.size() > 1 && folder.ends_with('/')) folder.pop_back();
    throw InputError(shown + ": is a folder; give a file name such as " + printable(folder) + "/" +
                     std::string(command) + std::string(facts.extensions.front()));
  }
  const std::string extension = lower_extension(path);
  if (std::find(facts.extensions.begin(), facts.extensions.end(), extension) !=
          facts.extensions.end() &&
      !extension.empty())
    return;
  throw InputError(
      shown + ": " + std::string(option) + " writes " + std::string(facts.description) +
      ", so its name ends in " + std::string(facts.named) +
      (extension.empty() ? " (it has no extension)" : " (not " + printable(extension) + ")"));
}

void check_output_names(CLI::App& app) {
  for (const OutputOption& output : kOutputOptions) {
    CLI::Option* option =
        app.get_subcommand(std::string(output.command))->get_option(std::string(output.option));
    option->each([output](const std::string& path) {
      check_output_name(output.command, output.shown, path, output.format);
    });
  }
}

}  // namespace skinray::cli
