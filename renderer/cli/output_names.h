// Output file names checked as the command line is parsed, before any work or file: a name
// that is a folder (`-o out/` or an existing `out`), or whose extension is not the format the
// option writes (`turntable --gif x.png`, `render -o x.gif`, `pose --out x.png`), is refused
// with what to give instead.
#pragma once

#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace skinray::cli {

// What an output option writes.
enum class OutputFormat {
  kImage,  // .png, .exr, .tif/.tiff, .jpg/.jpeg (image_output.h)
  kMesh,   // .ply, .obj (scenes/mesh_export.h)
  kGif,    // .gif
  kMp4,    // .mp4
  kChart,  // .svg, .png (stats --plot)
  kJunit,  // .xml
};

// Throws InputError when `path`, given to `option` of `command`, names a folder (it ends in '/'
// or is an existing folder) or its extension (any case) is not one of `format`'s:
//   "-o out: is a folder; give a file name such as out/compare.png"
//   "--gif x.png: --gif writes a GIF, so its name ends in .gif (not .png)".
void check_output_name(std::string_view command, std::string_view option, const std::string& path,
                       OutputFormat format);

// Attaches check_output_name to every file output of every command of `app` (one table: render
// and compare -o, pose --out, turntable --gif and --mp4, stats --plot, check --junit). CLI11 runs
// it as it reads the value, before any command's callback.
void check_output_names(CLI::App& app);

}  // namespace skinray::cli
