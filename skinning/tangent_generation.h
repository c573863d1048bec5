// MikkTSpace tangents (Mikkelsen 2008), which glTF 2.0 asks clients to generate when a
// primitive has a normal map and no TANGENT: the frame in which normal maps are baked.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/character.h"

namespace skinray {

// An indexed triangle mesh as the generator reads it: per-vertex positions, normals and the
// normal map's texture coordinates (same length), triangles indexing them (checked in range).
struct TangentMeshView {
  std::span<const glm::vec3> positions;
  std::span<const glm::vec3> normals;
  std::span<const glm::vec2> uvs;
  std::span<const glm::uvec3> triangles;
};

struct CornerTangents {
  // 3 per triangle, in triangle order: xyz the unit tangent (along increasing u), w = +-1 the
  // glTF handedness: bitangent = w (n x t).
  std::vector<glm::vec4> corners;
  // Corners left with the algorithm's default frame, (1, 0, 0) and w = +1: those of triangles
  // with no UV area that join no smooth group, and of zero-area triangles whose corners occur
  // in no other triangle.
  std::size_t default_corners = 0;
};

// MikkTSpace with its default settings (angular threshold 180 degrees), as the reference code
// computes it, in float: corners with equal position, normal and UV are one vertex (the index
// buffer need not share them); the tangents of the triangles around a vertex are averaged
// with angle weights, separately for each UV handedness, after projection onto the vertex's
// normal. Around a vertex with more than kMikkTSpaceExactValence triangles, all of one
// handedness are averaged together, where the reference would split off triangles whose
// projected tangents are exactly opposite (it costs the square of the valence): time is
// O(n log n) on any input.
inline constexpr std::size_t kMikkTSpaceExactValence = 32;
CornerTangents mikktspace_corner_tangents(const TangentMeshView& mesh);

struct TangentGenerationReport {
  std::size_t default_corners = 0;  // CornerTangents::default_corners
  std::size_t split_vertices = 0;   // vertices copied because their corners got two frames
};

// Sets mesh->tangents to the MikkTSpace tangents of its positions, normals and
// normal_map_texcoords() (which must not be empty). A vertex whose corners get different frames
// (the vertices on a mirror line of the UVs, where both handednesses meet) is copied, every
// attribute with it, so that each copy has one frame; triangles are re-pointed. Requires
// mesh->normals.
TangentGenerationReport generate_tangents(RestMesh* mesh);

}  // namespace skinray
