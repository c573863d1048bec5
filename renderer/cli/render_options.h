// The command-line options of RenderSettings (render, compare, turntable, report) and the
// process's own options (threads, memory), which no image depends on.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "renderer/tracing/render_settings.h"

namespace skinray::cli {

// What the process may use: worker threads and memory for its output images.
struct ProcessOptions {
  int threads = 0;        // --threads; 0: all cores
  int max_memory_mb = 0;  // --max-memory-mb; 0: half of the physical memory
  std::size_t max_memory_bytes() const { return std::size_t(max_memory_mb) << 20; }
};

// Adds --size WxH, --spp, --azimuth, --elevation, --fov, --key, --fill, --rim, --no-shadows,
// --no-normal-maps, --normal-map-transform, --mapped, --ambient, --diffuse, --specular,
// --shininess, --material, --tone, --exposure, --background R,G,B and --error-max to `command`, writing into `settings` (which
// holds the defaults shown in --help), and the process options (add_process_options). Sets
// settings.auto_size (until --size) and settings.auto_error_max (until --error-max NUMBER).
// With `facing` (a still's commands), also --facing into *facing (default auto), which --azimuth
// excludes and empties (StudyRequest::facing: the azimuth as given).
void add_render_options(CLI::App& command, RenderSettings& settings, ProcessOptions& process,
                        std::string* facing = nullptr);

// Adds --threads and --max-memory-mb.
void add_process_options(CLI::App& command, ProcessOptions& process);

// Rejects NaN and infinity, which CLI::Range and CLI::NonNegativeNumber let through (a NaN
// camera angle makes Embree abort on invalid rays).
CLI::Validator finite_number();

// Caps TBB's worker threads at `threads` (--threads) for as long as the result lives; 0: all
// cores (no cap, null).
std::unique_ptr<tbb::global_control> limit_threads(int threads);

}  // namespace skinray::cli
