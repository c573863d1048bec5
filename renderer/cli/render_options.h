// The command-line options of RenderSettings, shared by render, compare and turntable.
#pragma once

#include <CLI/CLI.hpp>

#include "renderer/render_settings.h"

namespace skinray::cli {

// Adds --size WxH, --spp, --azimuth, --elevation, --fov, --key, --fill, --rim, --no-shadows,
// --ambient, --diffuse, --specular, --shininess, --background R,G,B, --error-max and --threads
// to `command`, writing into `settings` (which holds the defaults shown in --help).
void add_render_options(CLI::App& command, RenderSettings& settings);

// "640x480" -> (640, 480). Throws InputError naming the option for anything else.
void parse_size(const std::string& text, int& width, int& height);

}  // namespace skinray::cli
