#include "skinning/tangent_generation.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>

// The steps and their order follow Mikkelsen's reference code, so that the results agree with
// it to float rounding (tests/reference/mikktspace_tangents.*): weld equal corners, set aside
// triangles with two equal corners, give each triangle its UV-gradient directions, find the
// neighbours across edges, grow one group per vertex and handedness over the neighbours, and
// average each group with angle weights. Only the triangle case is kept (no quads).

namespace skinray {

namespace {

constexpr uint32_t kNone = UINT32_MAX;

// The reference's test of a length or area being usable.
bool not_zero(float x) {
  return std::fabs(x) > FLT_MIN;
}

glm::vec3 normalize_safe(glm::vec3 v) {
  const float length = std::sqrt(glm::dot(v, v));
  return length != 0.0f ? v * (1.0f / length) : v;
}

// v with its component along the unit normal n removed, then normalized when not zero.
glm::vec3 project_normalized(glm::vec3 v, glm::vec3 n) {
  return normalize_safe(v - glm::dot(n, v) * n);
}

// FNV-1a over the words of a fixed-size key (float bits and indices).
template <std::size_t N>
struct WordsHash {
  std::size_t operator()(const std::array<uint32_t, N>& key) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t word : key) h = (h ^ word) * 1099511628211ull;
    return h;
  }
};

// Equal position, normal and UV (as floats, -0 = +0): one vertex. The lowest index stands for
// all of them, so that triangles share corners however the index buffer was written.
std::vector<uint32_t> weld_equal_vertices(const TangentMeshView& mesh) {
  using Key = std::array<uint32_t, 8>;
  auto bits = [](float x) {
    x += 0.0f;  // -0 -> +0
    uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
  };
  std::unordered_map<Key, uint32_t, WordsHash<8>> first;
  first.reserve(mesh.positions.size());
  std::vector<uint32_t> representative(mesh.positions.size());
  for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::vec3 p = mesh.positions[v], n = mesh.normals[v];
    const glm::vec2 uv = mesh.uvs[v];
    const Key key = {bits(p.x), bits(p.y), bits(p.z),  bits(n.x),
                     bits(n.y), bits(n.z), bits(uv.x), bits(uv.y)};
    representative[v] = first.try_emplace(key, v).first->second;
  }
  return representative;
}

enum TriangleFlag : uint8_t {
  kGroupWithAny = 1,      // no usable UV gradient: takes the handedness of the first group
  kOrientPreserving = 2,  // UV area positive
};

// One triangle with at least three distinct corner positions.
struct TriangleInfo {
  std::array<uint32_t, 3> vertex;  // welded
  uint32_t source = 0;             // index of the triangle in the mesh
  glm::vec3 os{0.0f}, ot{0.0f};    // unit directions of increasing u and v (signed by UV area)
  float mag_s = 0.0f, mag_t = 0.0f;
  uint8_t flags = kGroupWithAny;
  std::array<uint32_t, 3> neighbour = {kNone, kNone, kNone};  // across edge k (k -> k+1)
  std::array<uint32_t, 3> group = {kNone, kNone, kNone};      // of corner k
};

struct Group {
  uint32_t vertex = 0;  // welded
  bool orient_preserving = false;
  std::vector<uint32_t> triangles;
};

void init_uv_gradients(const TangentMeshView& mesh, TriangleInfo& info) {
  const glm::vec3 p0 = mesh.positions[info.vertex[0]];
  const glm::vec2 t0 = mesh.uvs[info.vertex[0]];
  const glm::vec2 t21 = mesh.uvs[info.vertex[1]] - t0, t31 = mesh.uvs[info.vertex[2]] - t0;
  const glm::vec3 d1 = mesh.positions[info.vertex[1]] - p0;
  const glm::vec3 d2 = mesh.positions[info.vertex[2]] - p0;
  const glm::vec3 os = t31.y * d1 - t21.y * d2;
  const glm::vec3 ot = -t31.x * d1 + t21.x * d2;
  const float signed_area_x2 = t21.x * t31.y - t21.y * t31.x;
  if (signed_area_x2 > 0.0f) info.flags |= kOrientPreserving;
  if (!not_zero(signed_area_x2)) return;
  const float abs_area = std::fabs(signed_area_x2);
  const float length_s = std::sqrt(glm::dot(os, os)), length_t = std::sqrt(glm::dot(ot, ot));
  const float sign = signed_area_x2 > 0.0f ? 1.0f : -1.0f;
  if (not_zero(length_s)) info.os = (sign / length_s) * os;
  if (not_zero(length_t)) info.ot = (sign / length_t) * ot;
  info.mag_s = length_s / abs_area;
  info.mag_t = length_t / abs_area;
  if (not_zero(info.mag_s) && not_zero(info.mag_t)) info.flags &= ~kGroupWithAny;
}

// Pairs each edge with one opposite edge of another triangle (same welded ends, other
// direction), as the reference does: in order of (lower end, higher end, triangle), each
// unpaired edge takes the first later opposite one that is unpaired. Within one pair of ends
// that is the same as each edge taking the earliest unpaired opposite edge before it, which
// two queues do in linear time however many triangles share the edge.
void find_neighbours(std::vector<TriangleInfo>& triangles) {
  // (lower end << 32 | higher end, corner 3 f + k): sorting the pairs orders by both.
  std::vector<std::pair<uint64_t, uint32_t>> edges;
  edges.reserve(3 * triangles.size());
  for (uint32_t f = 0; f < triangles.size(); ++f)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint64_t a = triangles[f].vertex[k], b = triangles[f].vertex[(k + 1) % 3];
      edges.emplace_back(std::min(a, b) << 32 | std::max(a, b), 3 * f + k);
    }
  std::sort(edges.begin(), edges.end());
  std::vector<uint32_t> waiting[2];  // unpaired corners of each direction, oldest first
  std::size_t head[2] = {0, 0};
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (i == 0 || edges[i].first != edges[i - 1].first) {
      for (int d = 0; d < 2; ++d) waiting[d].clear(), head[d] = 0;
    }
    const uint32_t f = edges[i].second / 3, k = edges[i].second % 3;
    const uint32_t low = static_cast<uint32_t>(edges[i].first >> 32);
    const int direction = triangles[f].vertex[k] == low ? 0 : 1;  // 0: low -> high
    const int other = 1 - direction;
    if (head[other] < waiting[other].size()) {
      const uint32_t corner = waiting[other][head[other]++];
      triangles[f].neighbour[k] = corner / 3;
      triangles[corner / 3].neighbour[corner % 3] = f;
    } else {
      waiting[direction].push_back(edges[i].second);
    }
  }
}

int corner_of(const TriangleInfo& info, uint32_t vertex) {
  for (int k = 0; k < 3; ++k)
    if (info.vertex[k] == vertex) return k;
  return -1;
}

// Grows group g from its seed over the neighbours that share its vertex, as the reference's
// depth-first recursion does (the edge after the corner first, then the one before), with an
// explicit stack so that a vertex of any valence is safe.
void grow_group(std::vector<TriangleInfo>& triangles, std::vector<Group>& groups, uint32_t g,
                uint32_t seed, int seed_corner) {
  Group& group = groups[g];
  std::vector<uint32_t> stack;
  auto push_neighbours = [&](const TriangleInfo& info, int k) {
    const uint32_t before = info.neighbour[(k + 2) % 3], after = info.neighbour[k];
    if (before != kNone) stack.push_back(before);
    if (after != kNone) stack.push_back(after);
  };
  push_neighbours(triangles[seed], seed_corner);
  while (!stack.empty()) {
    const uint32_t f = stack.back();
    stack.pop_back();
    TriangleInfo& info = triangles[f];
    const int k = corner_of(info, group.vertex);
    if (k < 0 || info.group[k] != kNone) continue;
    if ((info.flags & kGroupWithAny) && info.group[0] == kNone && info.group[1] == kNone &&
        info.group[2] == kNone) {
      // The first group to reach a triangle without UV gradients gives it its handedness.
      info.flags = static_cast<uint8_t>(info.flags & ~kOrientPreserving);
      if (group.orient_preserving) info.flags |= kOrientPreserving;
    }
    if (((info.flags & kOrientPreserving) != 0) != group.orient_preserving) continue;
    group.triangles.push_back(f);
    info.group[k] = g;
    push_neighbours(info, k);
  }
}

struct CornerFrame {
  glm::vec3 os{1.0f, 0.0f, 0.0f};
  bool orient_preserving = false;
};

// The angle-weighted average over `members` of their UV directions, projected onto the normal
// at `vertex`, at the corner where each meets it.
glm::vec3 average_tangent(const TangentMeshView& mesh, const std::vector<TriangleInfo>& triangles,
                          std::span<const uint32_t> members, uint32_t vertex) {
  glm::vec3 os(0.0f);
  for (uint32_t f : members) {
    const TriangleInfo& info = triangles[f];
    if (info.flags & kGroupWithAny) continue;
    const int k = corner_of(info, vertex);
    if (k < 0) continue;
    const uint32_t before = info.vertex[(k + 2) % 3], at = info.vertex[k],
                   after = info.vertex[(k + 1) % 3];
    const glm::vec3 n = mesh.normals[at], p = mesh.positions[at];
    const glm::vec3 edge1 = project_normalized(mesh.positions[before] - p, n);
    const glm::vec3 edge2 = project_normalized(mesh.positions[after] - p, n);
    const float angle = std::acos(std::clamp(glm::dot(edge1, edge2), -1.0f, 1.0f));
    os += angle * project_normalized(info.os, n);
  }
  return normalize_safe(os);
}

// The triangles of `group` whose tangents average into the corner of its triangle `member`:
// all but those whose projected directions (`projected`, per member: os and ot on the vertex's
// tangent plane) are exactly opposite to its own (the 180 degree threshold).
void subgroup_members(const std::vector<TriangleInfo>& triangles, const Group& group,
                      std::size_t member, std::span<const std::array<glm::vec3, 2>> projected,
                      std::vector<uint32_t>& members) {
  members.clear();
  const uint32_t face = group.triangles[member];
  const TriangleInfo& info = triangles[face];
  for (std::size_t i = 0; i < group.triangles.size(); ++i) {
    const uint32_t t = group.triangles[i];
    const bool any = ((info.flags | triangles[t].flags) & kGroupWithAny) != 0;
    const bool similar = any || t == face ||
                         (glm::dot(projected[member][0], projected[i][0]) > -1.0f &&
                          glm::dot(projected[member][1], projected[i][1]) > -1.0f);
    if (similar) members.push_back(t);
  }
  std::sort(members.begin(), members.end());
}

}  // namespace

CornerTangents mikktspace_corner_tangents(const TangentMeshView& mesh) {
  const std::vector<uint32_t> welded = weld_equal_vertices(mesh);
  const std::size_t triangle_count = mesh.triangles.size();

  // Triangles with two equal corner positions take their frames from other triangles at the
  // end. The others keep their order.
  std::vector<TriangleInfo> triangles;
  std::vector<uint32_t> degenerate;
  triangles.reserve(triangle_count);
  for (uint32_t t = 0; t < triangle_count; ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    TriangleInfo info;
    info.vertex = {welded[tri[0]], welded[tri[1]], welded[tri[2]]};
    info.source = t;
    const glm::vec3 p0 = mesh.positions[tri[0]], p1 = mesh.positions[tri[1]],
                    p2 = mesh.positions[tri[2]];
    if (p0 == p1 || p0 == p2 || p1 == p2)
      degenerate.push_back(t);
    else
      triangles.push_back(info);
  }
  for (TriangleInfo& info : triangles) init_uv_gradients(mesh, info);
  find_neighbours(triangles);

  std::vector<Group> groups;
  for (uint32_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      TriangleInfo& info = triangles[f];
      if ((info.flags & kGroupWithAny) || info.group[k] != kNone) continue;
      const uint32_t g = static_cast<uint32_t>(groups.size());
      groups.push_back({info.vertex[k], (info.flags & kOrientPreserving) != 0, {f}});
      info.group[k] = g;
      grow_group(triangles, groups, g, f, k);
    }

  std::vector<CornerFrame> frames(3 * triangle_count);
  std::vector<bool> assigned(3 * triangle_count, false);
  std::vector<uint32_t> members;
  std::vector<std::vector<uint32_t>> subgroups;
  std::vector<glm::vec3> subgroup_tangents;
  std::vector<std::array<glm::vec3, 2>> projected;
  for (uint32_t g = 0; g < groups.size(); ++g) {
    const Group& group = groups[g];
    auto assign = [&](const TriangleInfo& info, int k, glm::vec3 tangent) {
      const std::size_t corner = 3 * std::size_t{info.source} + k;
      frames[corner] = {tangent, group.orient_preserving};
      assigned[corner] = true;
    };
    if (group.triangles.size() > kMikkTSpaceExactValence) {
      // One average for the whole group (see the header).
      members = group.triangles;
      std::sort(members.begin(), members.end());
      const glm::vec3 tangent = average_tangent(mesh, triangles, members, group.vertex);
      for (uint32_t f : group.triangles) {
        const int k = corner_of(triangles[f], group.vertex);
        if (k >= 0 && triangles[f].group[k] == g) assign(triangles[f], k, tangent);
      }
      continue;
    }
    subgroups.clear();
    subgroup_tangents.clear();
    const glm::vec3 n = mesh.normals[group.vertex];
    projected.clear();
    for (uint32_t f : group.triangles)
      projected.push_back(
          {project_normalized(triangles[f].os, n), project_normalized(triangles[f].ot, n)});
    for (std::size_t i = 0; i < group.triangles.size(); ++i) {
      const TriangleInfo& info = triangles[group.triangles[i]];
      const int k = corner_of(info, group.vertex);
      if (k < 0 || info.group[k] != g) continue;
      subgroup_members(triangles, group, i, projected, members);
      const auto found = std::find(subgroups.begin(), subgroups.end(), members);
      const std::size_t s = static_cast<std::size_t>(found - subgroups.begin());
      if (found == subgroups.end()) {
        subgroups.push_back(members);
        subgroup_tangents.push_back(average_tangent(mesh, triangles, members, group.vertex));
      }
      assign(info, k, subgroup_tangents[s]);
    }
  }

  // A degenerate triangle's corner takes the frame of the first corner of a good triangle at
  // the same welded vertex.
  if (!degenerate.empty()) {
    std::unordered_map<uint32_t, std::size_t> first_corner;
    for (const TriangleInfo& info : triangles)
      for (int k = 0; k < 3; ++k) first_corner.try_emplace(info.vertex[k], 3 * info.source + k);
    for (uint32_t t : degenerate)
      for (int k = 0; k < 3; ++k) {
        const auto it = first_corner.find(welded[mesh.triangles[t][k]]);
        if (it == first_corner.end()) continue;
        frames[3 * std::size_t{t} + k] = frames[it->second];
        assigned[3 * std::size_t{t} + k] = assigned[it->second];
      }
  }

  CornerTangents result;
  result.corners.resize(3 * triangle_count);
  for (std::size_t c = 0; c < result.corners.size(); ++c) {
    // The reference's sign is +1 where the UV area is positive; glTF's v axis points down the
    // image, so its handedness is the opposite.
    result.corners[c] = glm::vec4(frames[c].os, frames[c].orient_preserving ? -1.0f : 1.0f);
    if (!assigned[c]) ++result.default_corners;
  }
  return result;
}

TangentGenerationReport generate_tangents(RestMesh* mesh) {
  const CornerTangents corners = mikktspace_corner_tangents(
      {mesh->positions, mesh->normals, mesh->normal_map_texcoords(), mesh->triangles});
  TangentGenerationReport report;
  report.default_corners = corners.default_corners;

  const std::size_t vertex_count = mesh->positions.size();
  mesh->tangents.assign(vertex_count, glm::vec4(0.0f));
  std::vector<bool> has_frame(vertex_count, false);
  // The copy of each (vertex, frame) made so far, to reuse: hashed, so that a vertex of any
  // valence costs linear time.
  using Key = std::array<uint32_t, 5>;
  auto key_of = [](uint32_t v, glm::vec4 frame) {
    Key key{v, 0, 0, 0, 0};
    std::memcpy(&key[1], &frame, sizeof frame);
    return key;
  };
  std::unordered_map<Key, uint32_t, WordsHash<5>> copies;
  std::vector<bool> split(vertex_count, false);
  for (std::size_t t = 0; t < mesh->triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh->triangles[t][k];
      const glm::vec4 frame = corners.corners[3 * t + k];
      if (!has_frame[v]) {
        has_frame[v] = true;
        mesh->tangents[v] = frame;
        continue;
      }
      if (mesh->tangents[v] == frame) continue;
      const auto [it, added] = copies.try_emplace(key_of(v, frame), 0u);
      if (added) {
        if (!split[v]) split[v] = true, ++report.split_vertices;
        it->second = mesh->append_copy(v);  // every attribute of v; its frame is this corner's
        mesh->tangents[it->second] = frame;
      }
      mesh->triangles[t][k] = it->second;
    }
  // Vertices no triangle uses keep a frame that is valid, if arbitrary.
  for (std::size_t v = 0; v < vertex_count; ++v)
    if (!has_frame[v]) mesh->tangents[v] = glm::vec4(1.0f, 0.0f, 0.0f, 1.0f);
  mesh->tangent_source = RestMesh::TangentSource::kGenerated;
  return report;
}

}  // namespace skinray
