#include "renderer/tracing/visible_error.h"

#include <algorithm>

#include "renderer/tracing/frame_renderer.h"
#include "skinning/joint_regions.h"

namespace skinray {

namespace {

// Grows the pixel rectangle [lo, hi) (empty when lo = hi) by [add_lo, add_hi).
void extend_pixels(glm::vec2& lo, glm::vec2& hi, glm::vec2 add_lo, glm::vec2 add_hi) {
  if (add_lo == add_hi) return;
  if (lo == hi) {
    lo = add_lo, hi = add_hi;
    return;
  }
  lo = glm::min(lo, add_lo), hi = glm::max(hi, add_hi);
}

}  // namespace

void JointVisibleError::merge(const JointVisibleError& other) {
  node = other.node;
  visible_error += other.visible_error;
  pixels += other.pixels;
  pixels_over_5 += other.pixels_over_5;
  pixels_over_15 += other.pixels_over_15;
  pixels_over_90 += other.pixels_over_90;
  extend_pixels(lo, hi, other.lo, other.hi);
}

VisibleErrorTally::VisibleErrorTally(const RayScene& scene, const PosedCharacter& posed,
                                     NormalMethod method)
    : scene_(&scene),
      posed_(&posed),
      method_(method),
      owners_(dominant_joint_nodes(scene.prepared())) {}

void VisibleErrorTally::add(const FrameHits& hits) {
  const PreparedCharacter& prepared = scene_->prepared();
  const double sample_area = 1.0 / double(hits.spp);
  std::map<int, JointVisibleError> region;
  for (std::size_t i = 0; i < hits.sample_count(); ++i) {
    const int32_t part = hits.part[i];
    if (part < 0 || prepared.parts[part].flat_shaded) continue;
    const glm::uvec3 corners = prepared.parts[part].triangles[hits.triangle[i]];
    const float u = hits.u[i], v = hits.v[i], w = 1.0f - u - v;
    const unsigned nearest = w >= u && w >= v ? corners.x : u >= v ? corners.y : corners.z;
    const int node = owners_[part][nearest];
    if (node < 0) continue;
    const double angle = sample_error_deg(hits, *scene_, *posed_, i, method_, NormalMethod::kExact);
    const std::size_t pixel = i / std::size_t(hits.spp);
    const glm::vec2 at(float(hits.region.x + int(pixel % std::size_t(hits.width))),
                       float(hits.region.y + int(pixel / std::size_t(hits.width))));
    JointVisibleError sample;
    sample.node = node;
    sample.pixels = sample_area;
    sample.visible_error = std::max(0.0, angle - kVisibleErrorFloorDeg) * sample_area;
    sample.pixels_over_5 = angle > 5.0 ? sample_area : 0.0;
    sample.pixels_over_15 = angle > 15.0 ? sample_area : 0.0;
    sample.pixels_over_90 = angle > 90.0 ? sample_area : 0.0;
    sample.lo = at, sample.hi = at + 1.0f;
    region[node].merge(sample);
  }
  const std::lock_guard lock(mutex_);
  regions_[{hits.region.y, hits.region.x}] = std::move(region);
}

std::vector<JointVisibleError> VisibleErrorTally::ranked() const {
  std::map<int, JointVisibleError> sums;
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [corner, region] : regions_)
      for (const auto& [node, add] : region) sums[node].merge(add);
  }
  std::vector<JointVisibleError> joints;
  for (const auto& [node, joint] : sums) joints.push_back(joint);
  // Stable: node order (the map's) on a tie.
  std::stable_sort(joints.begin(), joints.end(),
                   [](const JointVisibleError& a, const JointVisibleError& b) {
                     return a.visible_error > b.visible_error;
                   });
  return joints;
}

}  // namespace skinray
