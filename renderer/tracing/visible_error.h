// How much error each joint puts on screen in one view: over the samples of the view that hit the
// joint, the angle of one method's interpolated normal to exact's above a small floor, counted in
// pixels (a sample is 1/spp of a pixel). It grows with both the area and the size of the error,
// so a joint seen at a few vertices cannot outrank a large visible band by its maximum. Collected
// from the hits the renderer traces anyway (render_panels' tile observer): no extra rays.
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/tracing/frame_tracer.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// Angles up to this count as no visible error: shading differences below it are not seen.
inline constexpr double kVisibleErrorFloorDeg = 2.0;

// One joint's share of a view. A hit belongs to the joint of the triangle corner nearest to it
// (the largest barycentric weight), by that vertex's dominant joint (skinning/joint_regions.h).
struct JointVisibleError {
  int node = -1;  // into Character::nodes
  // Sum over the joint's samples of max(0, angle - kVisibleErrorFloorDeg) / spp: degree-pixels.
  double visible_error = 0.0;
  double pixels = 0.0;  // pixels of the view the joint covers (hit samples / spp)
  // Pixels whose samples are more than 5, 15 and 90 degrees off (90: a flipped normal).
  double pixels_over_5 = 0.0, pixels_over_15 = 0.0, pixels_over_90 = 0.0;
  // The pixels the joint covers, in the image's pixel coordinates ((0, 0) the top-left corner of
  // the top-left pixel): the pixel rectangle [lo, hi); what its close-up shows.
  glm::vec2 lo{0.0f}, hi{0.0f};
  // Adds another region's sums of the same joint.
  void merge(const JointVisibleError& other);
};

class VisibleErrorTally {
 public:
  // Tallies `method` against exact; `posed` must hold both methods' normals. `scene`, `posed`
  // must outlive this. Hits on flat-shaded parts are left out: every method gives the face
  // normal there.
  VisibleErrorTally(const RayScene& scene, const PosedCharacter& posed, NormalMethod method);

  // Adds the hits of one traced region. Safe to call concurrently (one call per tile): each
  // call sums its region alone and stores the sums under a lock; ranked() adds the regions up
  // in image order, so that the figures do not depend on which thread finished first.
  void add(const FrameHits& hits);

  // Every joint with a hit pixel, the largest visible error first (node order on a tie).
  std::vector<JointVisibleError> ranked() const;

 private:
  const RayScene* scene_;
  const PosedCharacter* posed_;
  NormalMethod method_;
  std::vector<std::vector<int>> owners_;  // dominant_joint_nodes of the prepared character
  mutable std::mutex mutex_;
  // Per traced region, by its top-left pixel (y, x): per joint node, its sums.
  std::map<std::pair<int, int>, std::map<int, JointVisibleError>> regions_;
};

}  // namespace skinray
