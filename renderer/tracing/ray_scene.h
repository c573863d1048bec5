// The Embree scene of one posed character: one triangle geometry per part, geometry ID = part
// index, vertices straight from the posed positions, which are relative to the pose's origin
// (PosedCharacter::origin, near the character): what Embree sees, and the camera framed on the
// posed bounds, do not depend on where the character stands in the world. For animation the scene
// can be dynamic (RTC_SCENE_FLAG_DYNAMIC, RTC_BUILD_QUALITY_LOW, geometry RTC_BUILD_QUALITY_REFIT)
// so that update() only refits the BVH while the topology stays the same.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "renderer/tracing/embree_device.h"
#include "skinning/posing.h"

namespace skinray {

// The largest coordinate the tracer lets reach Embree (scene bounds, camera, lights). Embree's
// float triangle test multiplies three coordinates (its distance is a triple product), so
// beyond about 7e12 it overflows to infinite hits, and infinite rays abort the process in its
// validity assertion (which itself allows 1.8e18). The camera and the lights, framed around the
// character, are held to the same bound, so a character can reach a few times less.
inline constexpr float kMaxTraceCoordinate = 1e12f;

// Throws InputError naming `source` and `what` unless every coordinate of `bounds` is finite and
// within kMaxTraceCoordinate of the origin.
void check_traceable(const Bounds& bounds, const std::string& source, const std::string& what);

struct RaySceneOptions {
  // true: refit on update() (animation); false: one MEDIUM-quality build (a single frame,
  // fastest to trace).
  bool dynamic = false;
};

class RayScene {
 public:
  // `prepared` (its triangles) must outlive the scene. Throws InputError when the posed bounds
  // are not traceable (check_traceable), std::runtime_error on an Embree error,
  // std::invalid_argument when `posed` does not match `prepared`.
  RayScene(const EmbreeDevice& device, const PreparedCharacter& prepared,
           const PosedCharacter& posed, const RaySceneOptions& options = {});
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  enum class Update {
    kRefit,    // dynamic scenes: refit the BVH over the new positions (static: rebuilds)
    kRebuild,  // build the BVH again from scratch
  };
  // New positions, same topology (same vertex count per part) and the same origin (pose every
  // frame with the first's, pose_at's `origin`). Throws std::invalid_argument when the counts or
  // the origins differ.
  void update(const PosedCharacter& posed, Update how = Update::kRefit);

  RTCScene get() const { return scene_; }
  const PreparedCharacter& prepared() const { return *prepared_; }
  std::size_t triangle_count() const { return triangle_count_; }
  // Posed vertices of `part` as Embree holds them: x, y, z per vertex; null for a part with no
  // triangles.
  const float* vertices(std::size_t part) const { return vertex_buffers_[part]; }
  // Posed bounds (as in PosedCharacter, relative to origin()) of the last build or update.
  const Bounds& bounds() const { return bounds_; }
  // The world point the scene's coordinates are relative to (PosedCharacter::origin).
  glm::dvec3 origin() const { return origin_; }

 private:
  void build(const PosedCharacter& posed);
  void copy_positions(const PosedCharacter& posed);

  const EmbreeDevice* device_;
  const PreparedCharacter* prepared_;
  RaySceneOptions options_;
  RTCScene scene_ = nullptr;
  std::vector<RTCGeometry> geometries_;  // per part; null for a part with no triangles
  std::vector<float*> vertex_buffers_;   // per part: Embree-owned float3 (stride 12)
  std::size_t triangle_count_ = 0;
  Bounds bounds_;
  glm::dvec3 origin_{0.0};
};

}  // namespace skinray
