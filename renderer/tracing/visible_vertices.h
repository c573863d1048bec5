// Which vertices a view sees: the corners of every triangle that a primary ray of the view hit.
// Collected from the hits the renderer traces anyway (render_panels' tile observer), so it costs
// no extra rays; compare --focus picks its close-up among these vertices.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "renderer/tracing/frame_tracer.h"
#include "skinning/posing.h"

namespace skinray {

class VisibleVertices {
 public:
  // Nothing visible yet. `prepared` must outlive this.
  explicit VisibleVertices(const PreparedCharacter& prepared);

  // Marks the corners of each triangle hit in `hits`. Safe to call concurrently (one call per
  // tile from the threads tracing them): the marks are relaxed atomic stores of one value.
  void add(const FrameHits& hits);

  bool visible(std::size_t part, std::size_t vertex) const { return marks_[part][vertex] != 0; }
  std::size_t count() const;

 private:
  const PreparedCharacter* prepared_;
  std::vector<std::vector<uint8_t>> marks_;  // per part, per prepared vertex: 1 when seen
};

}  // namespace skinray
