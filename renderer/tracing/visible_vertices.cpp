#include "renderer/tracing/visible_vertices.h"

#include <atomic>

namespace skinray {

VisibleVertices::VisibleVertices(const PreparedCharacter& prepared) : prepared_(&prepared) {
  marks_.reserve(prepared.parts.size());
  for (const PreparedMesh& mesh : prepared.parts) marks_.emplace_back(mesh.vertex_count, 0);
}

void VisibleVertices::add(const FrameHits& hits) {
  for (std::size_t i = 0; i < hits.sample_count(); ++i) {
    const int32_t part = hits.part[i];
    if (part < 0) continue;
    const glm::uvec3 corners = prepared_->parts[part].triangles[hits.triangle[i]];
    std::vector<uint8_t>& marks = marks_[part];
    for (int k = 0; k < 3; ++k) {
      // Neighbouring samples mostly hit marked vertices: reading first keeps the cache lines
      // shared between the threads.
      std::atomic_ref<uint8_t> mark(marks[corners[k]]);
      if (!mark.load(std::memory_order_relaxed)) mark.store(1, std::memory_order_relaxed);
    }
  }
}

std::size_t VisibleVertices::count() const {
  std::size_t n = 0;
  for (const std::vector<uint8_t>& marks : marks_)
    for (uint8_t mark : marks) n += mark;
  return n;
}

}  // namespace skinray
