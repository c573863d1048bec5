// One place that makes a still, as pbrt's cpu/render.cpp is to cmd/pbrt.cpp: from a request
// (the character, the reference, the methods, the render settings and the size of the output)
// to the character loaded with its animation and time resolved, prepared for the reference,
// posed for shading (once per skinning model), the panel sized, the output's memory checked
// before any work, the ray scene built and the camera framed. `skinray render`, `compare` (both
// layouts), `report`, `check` and `turntable` each make one Study; the command line only parses
// options into the request and prints what the study and the figures give.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "renderer/facing.h"
#include "renderer/figures/close_up_focus.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "renderer/tracing/render_settings.h"
#include "scenes/character_request.h"
#include "scenes/reference.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray {

struct StudyRequest {
  CharacterRequest character = {};
  Reference reference = {};
  // The methods each pose computes; empty: every method of the pose's skinning model with exact
  // and the reference (methods_with_reference).
  std::vector<NormalMethod> methods = {};
  RenderSettings settings = {};  // with settings.auto_size the panel takes the posed bounds' shape
  // The output: images of `panels` panels, `error_panels` of them error views (the renderer's
  // working memory for them), checked against `max_memory_bytes` before anything is loaded;
  // 0 panels: not checked.
  int panels = 1, error_panels = 0;
  std::size_t max_memory_bytes = 0;  // 0: half of the physical memory
  // false: load and prepare only (a turntable poses every frame itself).
  bool still = true;
  // Each pose's statistics against exact, recomputed and the limit (character_error_stats).
  bool stats = false;
  // The close-up's joint (--focus): auto, none or a joint's name, checked against the character
  // as soon as it is prepared, before it is posed.
  std::string focus = "none";
  // Where the still is seen from: "" keeps settings.framing.azimuth_deg as given (--azimuth);
  // else auto, front, back, left or right (renderer/facing.h), checked before anything loads.
  std::string facing = {};
  // Called once the character is loaded, before anything else may fail: the command prints the
  // load warnings (print_load_warnings) where the user looks, whatever happens next.
  std::function<void(const LoadedCharacter&)> on_loaded = {};
};

// One skinning model's pose of the study's character at its time.
struct StudyPose {
  SkinningModel skinning = SkinningModel::kLinearBlend;
  PosedCharacter posed;                      // posed for shading (pose_for_shading)
  std::optional<CharacterErrorStats> stats;  // with StudyRequest::stats
  std::unique_ptr<RayScene> scene;
};

// Seconds from the study's start: loading, posing (and statistics), building the ray scenes.
struct StudyTimes {
  double load = 0.0, pose = 0.0, scene = 0.0;
};

class Study {
 public:
  // Throws InputError for a request that cannot be met (an output too large for the memory
  // limit, a character that does not load, an animation or time that does not exist). Starts
  // loading the image module (preload_image_library): every study ends in an image.
  explicit Study(const StudyRequest& request);
  Study(const Study&) = delete;
  Study& operator=(const Study&) = delete;

  const Reference& reference() const { return reference_; }
  const LoadedCharacter& loaded() const { return loaded_; }
  const PreparedCharacter& prepared() const { return prepared_; }
  const EmbreeDevice& device() const { return *device_; }
  // What the output's memory leaves under the limit, in bytes.
  std::size_t spare_memory_bytes() const { return spare_memory_bytes_; }
  const StudyTimes& times() const { return times_; }

  // With StudyRequest::still: one pose per model of request.character.skinnings, in that order;
  // the settings sized (auto_panel_size of every pose's bounds with settings.auto_size); the
  // view framed on every pose's bounds.
  const std::vector<StudyPose>& poses() const { return poses_; }
  const StudyPose& pose() const;  // the first; only with StudyRequest::still
  const RenderSettings& settings() const { return settings_; }
  const FrameView& view() const { return view_; }
  const FocusRequest& focus() const { return focus_; }  // StudyRequest::focus
  // How the azimuth was chosen; none when StudyRequest::facing is empty or without a still.
  const std::optional<FacingChoice>& facing() const { return facing_; }

  // What a still's title line says of the study: "CesiumMan.glb   animation #0   t = 1.000 s"
  // with the rule that chose the time ("(the worst error of eq2)", "(the most bent pose)") and
  // its notes (flat-shaded parts, the skinning model and the reference, or with several
  // models "one row per skinning").
  std::string title() const;
  // The flat-shading note of the title: "" when every part has normals, else
  // "   3 parts flat-shaded (no NORMAL, glTF 2.0)" or, with --smooth-missing-normals,
  // "   missing normals smoothed (--smooth-missing-normals)".
  std::string missing_normals_note() const;

 private:
  Reference reference_;
  std::size_t spare_memory_bytes_ = 0;
  LoadedCharacter loaded_;
  PreparedCharacter prepared_;  // of loaded_.character
  std::unique_ptr<EmbreeDevice> device_;
  std::vector<StudyPose> poses_;
  RenderSettings settings_;
  FrameView view_;
  FocusRequest focus_;
  std::optional<FacingChoice> facing_;
  StudyTimes times_;
};

// What a still's title adds for the skinning: "" for linear blend skinning (what glTF says, so
// that its titles stay as they were), "   dual quaternion skinning" otherwise.
std::string skinning_title_note(SkinningModel skinning);

// Bytes the output images of `panels` panels of `pixels` pixels each need (panels, layout, 8-bit
// copy, encoded file).
std::size_t output_image_bytes(std::size_t pixels, int panels);

// `max_memory_bytes` (--max-memory-mb), or 0: half of the physical memory.
std::size_t memory_limit_bytes(std::size_t max_memory_bytes);

// Throws InputError, before any work, when the output images of `panels` panels of `settings`'
// size (with settings.auto_size at most max_auto_panel_pixels()) and the renderer's working
// memory for `error_panels` error views need more than `max_memory_bytes` (0: half of the
// physical memory). The working memory counts every thread TBB may start. Returns the bytes left
// under that limit.
std::size_t check_output_memory(const RenderSettings& settings, int panels, int error_panels,
                                std::size_t max_memory_bytes);

}  // namespace skinray
