// The command-line options of RenderSettings, shared by render, compare and turntable.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "renderer/figures/close_up_focus.h"
#include "renderer/tracing/render_settings.h"
#include "skinning/base/bounds.h"
#include "skinning/normal_methods.h"

namespace skinray::cli {

// Adds --size WxH, --spp, --azimuth, --elevation, --fov, --key, --fill, --rim, --no-shadows,
// --no-normal-maps, --normal-map-transform, --mapped, --ambient, --diffuse, --specular,
// --shininess, --background R,G,B, --error-max, --threads and
// --max-memory-mb to `command`, writing into `settings` (which holds the defaults shown in --help).
// Sets settings.auto_size (until --size) and settings.auto_error_max (until --error-max NUMBER).
void add_render_options(CLI::App& command, RenderSettings& settings);

// Throws InputError for --mapped against the limit reference, which has no tangent frame and so
// no normal-mapped normal.
void check_mapped_errors(const RenderSettings& settings, NormalMethod reference);

// --error-max TEXT: "auto" or degrees in [0.1, 180]. Throws InputError for anything else.
void parse_error_max(const std::string& text, RenderSettings& settings);

// --normal-map-transform TEXT: "exact" or "tbn". Throws InputError for anything else.
NormalMapTransform parse_normal_map_transform(const std::string& text);

// `settings` at auto_panel_size of `bounds` seen at its framing when settings.auto_size (no
// --size), else unchanged.
RenderSettings with_panel_size(const RenderSettings& settings, const Bounds& bounds);

// Bytes the output images of `panels` panels of width x height need (panels, layout, 8-bit
// copy, encoded file).
std::size_t output_image_bytes(int width, int height, int panels);

// Throws InputError, before any work, when the output images of `panels` panels at
// settings.width x settings.height (and the renderer's working memory for `error_panels` error
// views) need more than settings.max_memory_mb (--max-memory-mb; 0: half of the physical
// memory). An automatic size has about as many pixels as the default 640x480. Returns the bytes
// left under that limit.
std::size_t check_output_memory(const RenderSettings& settings, int panels, int error_panels = 0);

// Rejects NaN and infinity, which CLI::Range and CLI::NonNegativeNumber let through (a NaN
// camera angle makes Embree abort on invalid rays).
CLI::Validator finite_number();

// "640x480" -> (640, 480). Throws InputError naming the option for anything else.
void parse_size(const std::string& text, int& width, int& height);

// Caps TBB's worker threads at `threads` (--threads) for as long as the result lives; 0: all
// cores (no cap, null).
std::unique_ptr<tbb::global_control> limit_threads(int threads);

// The methods a comparison shows besides exact: default_compared_methods(skinning) (LBS: the
// paper's eq2 and eq3; DQS: rotation), then each method in `added` (--methods: LBS blended,
// recomputed; DQS recomputed) that is not there yet. Throws InputError naming an unknown method
// or one of the other skinning model.
std::vector<NormalMethod> compared_methods(const std::vector<std::string>& added,
                                           SkinningModel skinning = SkinningModel::kLinearBlend);

// `text` of `option` (--focus): "auto", "none", or a joint of `prepared` by name. Throws
// InputError naming the option and listing the joints for an unknown name.
FocusRequest focus_request(const std::string& text, const PreparedCharacter& prepared,
                           const char* option);

}  // namespace skinray::cli
