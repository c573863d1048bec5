#include "renderer/turntable/turntable.h"
#include "renderer/parallel.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <future>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "renderer/figures/compare_still.h"
#include "renderer/figures/panel_size.h"
#include "renderer/images/image_library.h"
#include "renderer/images/image_output.h"
#include "renderer/tracing/auto_scale.h"
#include "renderer/tracing/ray_scene.h"
#include "scenes/atomic_file.h"
#include "skinning/base/timer.h"
#include "skinning/character.h"

namespace skinray {

namespace fs = std::filesystem;

std::string frame_file_name(int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.png", frame);
  return name;
}

fs::path frame_path(const fs::path& folder, int frame) {
  return folder / frame_file_name(frame);
}

std::vector<int> frames_to_render(const fs::path& folder, std::span<const int> frames) {
  std::vector<int> missing;
  for (int f : frames) {
    std::error_code ec;
    if (!fs::is_regular_file(frame_path(folder, f), ec)) missing.push_back(f);
  }
  return missing;
}

TurntableMotion turntable_motion(const LoadedCharacter& loaded, bool hold_time, int frame_count,
                                 float azimuth0_deg, float orbit_deg) {
  TurntableMotion motion;
  motion.frame_count = frame_count;
  motion.azimuth0_deg = azimuth0_deg;
  motion.orbit_deg = orbit_deg;
  if (loaded.animation >= 0 && !hold_time) {
    motion.end_time = loaded.character.animations[loaded.animation].end_time();
  } else {
    motion.hold_time = loaded.time;
  }
  return motion;
}

double TurntableMotion::time(int frame) const {
  if (hold_time) return *hold_time;
  return end_time * frame / frame_count;
}

float TurntableMotion::azimuth_deg(int frame) const {
  return azimuth0_deg + orbit_deg * static_cast<float>(frame) / static_cast<float>(frame_count);
}

glm::dvec3 turntable_origin(const PreparedCharacter& prepared, int animation, double time,
                            SkinningModel skinning) {
  return sample_frame_pose(*prepared.character, animation, time, skinning).origin;
}

Bounds animation_bounds(const PreparedCharacter& prepared, int animation,
                        std::span<const double> times, SkinningModel skinning,
                        std::optional<glm::dvec3> origin) {
  if (times.empty()) return Bounds{glm::vec3(0.0f), glm::vec3(0.0f)};
  if (!origin) origin = turntable_origin(prepared, animation, times.front(), skinning);
  Bounds bounds;
  for (double t : times)
    bounds.extend(
        pose_at(prepared, animation, t, {}, tbb_ranges(), skinning, false, origin).bounds);
  return bounds;
}

std::vector<FrameView> turntable_views(const Bounds& box, const TurntableMotion& motion,
                                       const RenderSettings& settings) {
  std::vector<FrameView> views;
  const glm::vec3 center = box.center();
  float distance = 0.0f;
  for (int k = 0; k < motion.frame_count; ++k) {
    RenderSettings frame_settings = settings;
    frame_settings.framing.azimuth_deg = motion.azimuth_deg(k);
    views.push_back(make_frame_view(box, frame_settings));
    distance = std::max(distance, glm::length(views.back().camera.position - center));
  }
  // Moving a camera back along its axis keeps what it saw inside its view.
  for (FrameView& view : views) view.camera.position = center - distance * view.camera.forward;
  return views;
}

std::vector<int> scale_prepass_frames(int frame_count) {
  const int count = std::min(frame_count, kScalePrepassFrames);
  std::vector<int> frames;
  for (int i = 0; i < count; ++i) frames.push_back(int(std::int64_t(i) * frame_count / count));
  return frames;
}

namespace {

std::string frame_title(const TurntableJob& job, int frame) {
  char suffix[96];
  std::snprintf(suffix, sizeof suffix, "t = %.3f s, frame %d of %d", job.motion.time(frame),
                frame + 1, job.motion.frame_count);
  return job.title.empty() ? std::string(suffix) : job.title + ", " + suffix;
}

}  // namespace

TurntableFraming turntable_framing(const TurntableJob& job) {
  const PreparedCharacter& prepared = *job.prepared;
  std::vector<double> all_times(job.motion.frame_count);
  for (int k = 0; k < job.motion.frame_count; ++k) all_times[k] = job.motion.time(k);
  TurntableFraming framing;
  framing.origin = turntable_origin(prepared, job.animation, job.motion.time(0), job.skinning);
  framing.box = animation_bounds(prepared, job.animation, all_times, job.skinning, framing.origin);
  check_traceable(framing.box, prepared.character->source, "the character over the turntable");
  return framing;
}

TurntableResult render_turntable(const EmbreeDevice& device, const TurntableJob& job) {
  TurntableResult result;
  if (job.frames.empty()) return result;
  const PreparedCharacter& prepared = *job.prepared;
  const int n = job.motion.frame_count;

  Timer timer;
  const TurntableFraming framing = job.framing ? *job.framing : turntable_framing(job);
  const glm::dvec3 origin = framing.origin;
  const Bounds& box = framing.box;
  std::vector<float> azimuths(n);
  for (int k = 0; k < n; ++k) azimuths[k] = job.motion.azimuth_deg(k);
  RenderSettings settings = sized_settings(job.settings, box, azimuths);
  const std::vector<FrameView> views = turntable_views(box, job.motion, settings);
  result.times.posing += timer.lap();
  result.width = settings.width, result.height = settings.height;

  std::vector<NormalMethod> methods;
  if (job.compare) {
    methods.push_back(NormalMethod::kExact);
    for (NormalMethod m : job.compared)
      if (m != NormalMethod::kExact) methods.push_back(m);
  } else {
    methods.push_back(job.method);
  }

  std::unique_ptr<RayScene> scene;
  auto pose_frame = [&](int frame) {
    timer.lap();
    PosedCharacter posed = pose_for_shading(prepared, job.animation, job.motion.time(frame),
                                            methods, job.skinning, settings.shading, origin);
    result.times.posing += timer.lap();
    if (!scene)
      scene = std::make_unique<RayScene>(device, prepared, posed, RaySceneOptions{.dynamic = true});
    else
      scene->update(posed, RayScene::Update::kRefit);
    result.times.bvh += timer.lap();
    return posed;
  };

  if (job.compare && settings.auto_error_max) {
    RenderSettings coarse = settings;
    coarse.width = std::max(8, settings.width / kScalePrepassDivisor);
    coarse.height = std::max(8, settings.height / kScalePrepassDivisor);
    coarse.spp = 1;
    std::vector<PanelSpec> specs;
    for (std::size_t m = 1; m < methods.size(); ++m)
      specs.push_back({PanelSpec::Kind::kError, methods[m], NormalMethod::kExact});
    std::vector<float> pixel_deg;
    for (int frame : scale_prepass_frames(n)) {
      const PosedCharacter posed = pose_frame(frame);
      timer.lap();
      for (const PanelImage& panel :
           render_panels(*scene, posed, views[frame], coarse, specs).panels)
        pixel_deg.insert(pixel_deg.end(), panel.pixel_values.begin(), panel.pixel_values.end());
      result.times.tracing += timer.lap();
    }
    settings.error_max_deg = float(auto_error_max_deg(pixel_deg));
    settings.auto_error_max = false;  // one scale for every frame
  }
  result.error_max_deg = settings.error_max_deg;

  // Frames are written in order on one thread while the next are traced. Until that thread is
  // free, and until OpenImageIO has loaded, finished frames wait in memory (up to
  // job.max_unwritten_bytes): the first 0.3 s are spent tracing rather than waiting.
  struct Batch {
    std::vector<std::pair<int, Image>> frames;
    std::vector<int> written;  // by the writer, in order
    std::size_t bytes = 0;
  };
  Batch writing, waiting;
  // After the batches: its destructor waits for the thread. (Should tracing throw, the frames
  // of a batch being written go unreported; their files are complete, and a rerun skips them.)
  std::future<void> writer;
  auto finish_write = [&] {
    if (!writer.valid()) return;
    std::exception_ptr error;
    try {
      writer.get();
    } catch (...) {
      error = std::current_exception();
    }
    for (int frame : writing.written) {
      ++result.rendered;
      if (job.on_frame_written) job.on_frame_written(frame);
    }
    writing = {};
    if (error) std::rethrow_exception(error);  // a write error, after the frames before it
  };
  auto start_write = [&] {
    writing = std::exchange(waiting, {});
    writer = std::async(std::launch::async, [&result, &writing, &job] {
      const Timer write_timer;
      for (const auto& [frame, image] : writing.frames) {
        write_image(image, frame_path(job.folder, frame));
        writing.written.push_back(frame);
      }
      result.times.writing += write_timer.seconds();
    });
  };
  for (int frame : job.frames) {
    const PosedCharacter posed = pose_frame(frame);
    timer.lap();
    const FrameView& view = views[frame];
    Image image;
    if (job.compare) {
      CompareStill still =
          render_compare_still(*scene, posed, view, job.compared, frame_title(job, frame), settings,
                               {.skinning = job.skinning, .merge_agreeing = false});
      image = std::move(still.layout.image);
    } else {
      image = render_method(*scene, posed, view, job.method, settings);
    }
    result.times.tracing += timer.lap();

    waiting.bytes += image.pixels.size() * sizeof(glm::vec3);
    waiting.frames.emplace_back(frame, std::move(image));
    // No writer thread is started while OpenImageIO loads: starting one waits for the load to
    // end.
    const bool hold = writer.valid()
                          ? writer.wait_for(std::chrono::seconds(0)) != std::future_status::ready
                          : !image_library_loaded();
    if (hold && writing.bytes + waiting.bytes <= job.max_unwritten_bytes) continue;
    finish_write();
    start_write();
  }
  finish_write();
  if (!waiting.frames.empty()) {
    start_write();
    finish_write();
  }
  return result;
}

FrameTimes& FrameTimes::operator+=(const FrameTimes& other) {
  posing += other.posing;
  bvh += other.bvh;
  tracing += other.tracing;
  writing += other.writing;
  return *this;
}

}  // namespace skinray
