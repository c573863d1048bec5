// Turntable animations: where the frames go, what time and camera angle each frame has, the
// framing box over the whole animation, and the render loop (one Embree scene, refitted).
// Which frames a run renders (--range, --shard) and its progress line are the CLI's.
// Assembling the frames into a GIF or an MP4 is in renderer/images/video_output.h.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/render_settings.h"
#include "scenes/character_request.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// "frame_0000.png": four digits at least, so that a shell glob sorts frames in order.
std::string frame_file_name(int frame);
std::filesystem::path frame_path(const std::filesystem::path& folder, int frame);

// The frames of `frames` that have no file under their final name in `folder`. Frames are
// written through AtomicOutput, so a file under the final name is always complete.
std::vector<int> frames_to_render(const std::filesystem::path& folder, std::span<const int> frames);

// Time and camera angle of each frame: the animation plays once over the frames, from 0 (where
// a glTF clip starts) to end_time (t_k = end k / N, so frame N would be frame 0 again: a loop
// closes) unless `hold_time` is set; the camera turns by orbit_deg over the frames
// (azimuth0 + orbit k / N).
struct TurntableMotion {
  int frame_count = 24;
  double end_time = 0.0;
  std::optional<double> hold_time = {};
  float azimuth0_deg = 30.0f;
  float orbit_deg = 360.0f;

  double time(int frame) const;
  float azimuth_deg(int frame) const;
};

// The motion of `frame_count` frames from `azimuth0_deg`, turning `orbit_deg`: over the whole
// animation, or holding loaded.time when `hold_time` (the user gave --time) or there is none.
TurntableMotion turntable_motion(const LoadedCharacter& loaded, bool hold_time, int frame_count,
                                 float azimuth0_deg, float orbit_deg);

// The union of the posed bounds (posed by `skinning`) at every time in `times` (positions
// only), so that a camera framed on it keeps the character in the image over the whole
// animation. Every time is posed relative to one origin (PosedCharacter::origin): `origin`, by
// default the frame origin at times[0] (turntable_origin).
Bounds animation_bounds(const PreparedCharacter& prepared, int animation,
                        std::span<const double> times,
                        SkinningModel skinning = SkinningModel::kLinearBlend,
                        std::optional<glm::dvec3> origin = std::nullopt);

// The world point every frame of a turntable is posed relative to: the frame origin at
// `time` (the motion's first frame, whichever frames a shard renders), so that the frames share
// one ray scene and camera frame.
glm::dvec3 turntable_origin(const PreparedCharacter& prepared, int animation, double time,
                            SkinningModel skinning);

// The view of every frame (index = frame): the camera at motion.azimuth_deg(k), framed on
// `box`, all at the largest of the per-frame framing distances, so that the character keeps its
// size on screen as the camera turns and never leaves the image. Lights follow the camera.
std::vector<FrameView> turntable_views(const Bounds& box, const TurntableMotion& motion,
                                       const RenderSettings& settings);

// Seconds spent per stage, summed over frames.
struct FrameTimes {
  double posing = 0.0;   // animation sampling and skinning (positions and normals)
  double bvh = 0.0;      // Embree geometry update and refit (or the first build)
  double tracing = 0.0;  // rays, shading, layout
  double writing = 0.0;  // PNG encoding and rename (overlapped with the next frame)
  FrameTimes& operator+=(const FrameTimes& other);
};

// Where every frame of a turntable is posed and framed: the origin they are all posed relative
// to (turntable_origin) and the union of their bounds (animation_bounds over every frame time).
struct TurntableFraming {
  glm::dvec3 origin{0.0};
  Bounds box;
};

// One turntable run: the frames to render of one character's animation.
struct TurntableJob {
  const PreparedCharacter* prepared = nullptr;           // not owned
  int animation = -1;                                    // -1: rest pose
  SkinningModel skinning = SkinningModel::kLinearBlend;  // how every frame is posed
  TurntableMotion motion;
  RenderSettings settings;
  // One method's image per frame, or (compare) the comparison layout of exact against
  // `compared` (compare_still.h). The methods must be the skinning model's.
  bool compare = false;
  NormalMethod method = NormalMethod::kExact;
  std::vector<NormalMethod> compared = {};
  std::string title = {};  // compare: the start of each frame's title line (model, animation)
  std::filesystem::path folder;
  std::vector<int> frames = {};  // to render, ascending (already without complete ones)
  // Called with each frame's index once its file is complete under its final name (from the
  // thread that renders, in frame order, after the writer's whole batch); may be empty.
  std::function<void(int frame)> on_frame_written = {};
  // Finished frames not yet written are kept in memory up to this many bytes (one frame more at
  // most): while the writer is busy, and while OpenImageIO loads.
  std::size_t max_unwritten_bytes = std::size_t{256} << 20;
  // turntable_framing(*this), when the caller has it already (the command computes it before it
  // makes the folder); none: render_turntable computes it.
  std::optional<TurntableFraming> framing = {};
};

// The framing of every frame of `job` (its whole motion, whichever frames it renders). Throws
// InputError when the character cannot be traced over it (check_traceable).
TurntableFraming turntable_framing(const TurntableJob& job);

struct TurntableResult {
  int rendered = 0;
  FrameTimes times;
  int width = 0, height = 0;   // the panel size used (settings', or automatic)
  double error_max_deg = 0.0;  // compare: the error scale used (settings', or automatic)
};

// Frames of the automatic error scale's pre-pass: this many evenly spaced frames of the whole
// turntable (all of them if it has fewer), each traced at kScalePrepassDivisor times fewer
// pixels per side with one sample per pixel.
inline constexpr int kScalePrepassFrames = 8;
inline constexpr int kScalePrepassDivisor = 4;
std::vector<int> scale_prepass_frames(int frame_count);

// Renders job.frames into job.folder (frame_path), each written atomically. The Embree scene is
// built once (dynamic) and refitted for every later frame: the topology never changes. The
// framing box is the union of the posed bounds at every frame time of the whole animation (not
// only the selected frames), so that shards of one turntable frame it identically. For the
// same reason the automatic choices depend on the whole turntable only: with
// settings.auto_size the panel size is auto_panel_size of that box over every frame's azimuth;
// with job.compare and settings.auto_error_max the error scale is auto_error_max_deg of the
// error panels of scale_prepass_frames (a pre-pass, before the first frame), one for all frames.
TurntableResult render_turntable(const EmbreeDevice& device, const TurntableJob& job);

}  // namespace skinray
