// The Embree scene of one posed character: one triangle geometry per part, geometry ID = part
// index, vertices straight from the posed positions. For animation the scene can be dynamic
// (RTC_SCENE_FLAG_DYNAMIC, RTC_BUILD_QUALITY_LOW, geometry RTC_BUILD_QUALITY_REFIT) so that
// update() only refits the BVH while the topology stays the same.
#pragma once

#include <cstddef>
#include <vector>

#include <embree3/rtcore.h>

#include "renderer/tracing/embree_device.h"
#include "skinning/posing.h"

namespace skinray {

struct RaySceneOptions {
  // true: refit on update() (animation); false: one MEDIUM-quality build (a single frame,
  // fastest to trace).
  bool dynamic = false;
};

class RayScene {
 public:
  // `prepared` (its triangles) must outlive the scene. Throws std::runtime_error on an Embree
  // error, std::invalid_argument when `posed` does not match `prepared`.
  RayScene(const EmbreeDevice& device, const PreparedCharacter& prepared,
           const PosedCharacter& posed, const RaySceneOptions& options = {});
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  enum class Update {
    kRefit,    // dynamic scenes: refit the BVH over the new positions (static: rebuilds)
    kRebuild,  // build the BVH again from scratch
  };
  // New positions, same topology (same vertex count per part). Throws std::invalid_argument
  // when the counts differ.
  void update(const PosedCharacter& posed, Update how = Update::kRefit);

  RTCScene get() const { return scene_; }
  const PreparedCharacter& prepared() const { return *prepared_; }
  std::size_t triangle_count() const { return triangle_count_; }
  // Posed vertices of `part` as Embree holds them: x, y, z per vertex; null for a part with no
  // triangles.
  const float* vertices(std::size_t part) const { return vertex_buffers_[part]; }
  // Posed bounds (as in PosedCharacter) of the last build or update.
  const Bounds& bounds() const { return bounds_; }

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
};

}  // namespace skinray
