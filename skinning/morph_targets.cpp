#include "skinning/morph_targets.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "skinning/angle_error.h"
#include "skinning/animation.h"
#include "skinning/rest_preparation.h"

namespace skinray {
namespace {

bool finite(glm::vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void check_deltas(const std::vector<glm::vec3>& deltas, std::size_t n, const std::string& what) {
  if (!deltas.empty() && deltas.size() != n)
    throw InputError(what + ": " + std::to_string(deltas.size()) + " deltas for " +
                     std::to_string(n) + " vertices");
  for (std::size_t v = 0; v < deltas.size(); ++v)
    if (!finite(deltas[v]))
      throw InputError(what + ": vertex " + std::to_string(v) + " has a non-finite delta");
}

bool nonzero(const std::vector<glm::vec3>& deltas, std::size_t v) {
  return !deltas.empty() && deltas[v] != glm::vec3(0.0f);
}

// Compressed rows: the items of each of `count` keys, from (key, item) pairs.
struct Adjacency {
  std::vector<uint32_t> start, items;  // key k's items: items[start[k] .. start[k + 1])
  Adjacency(std::size_t count, const std::vector<std::pair<uint32_t, uint32_t>>& pairs)
      : start(count + 1, 0), items(pairs.size()) {
    for (const auto& [key, item] : pairs) ++start[key + 1];
    for (std::size_t k = 0; k < count; ++k) start[k + 1] += start[k];
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& [key, item] : pairs) items[fill[key]++] = item;
  }
};

glm::vec3 frame_vector(const TangentFrame& frame, float c, float s) {
  return c * frame.t1 + s * frame.t2;
}

}  // namespace

std::vector<PreparedMorphTarget> prepare_morph_targets(const RestMesh& mesh,
                                                       const PreparedMesh& prepared,
                                                       const std::string& what) {
  std::vector<PreparedMorphTarget> out;
  if (mesh.morph_targets.empty()) return out;
  const std::size_t n = prepared.vertex_count;
  const std::size_t groups = prepared.weld_group_count;
  const std::vector<glm::uvec3>& triangles = prepared.triangles;

  // Once for all targets: each face's gradient basis and area (0: carries no gradient), which
  // faces touch a vertex, which vertices share a welded point.
  std::vector<std::array<glm::dvec3, 3>> basis;
  std::vector<double> face_area;
  std::vector<std::pair<uint32_t, uint32_t>> vertex_faces, group_vertices;
  if (!prepared.flat_shaded) {
    basis.resize(triangles.size());
    face_area.resize(triangles.size());
    for (std::size_t f = 0; f < triangles.size(); ++f) {
      const glm::uvec3& t = triangles[f];
      const glm::dvec3 x[3] = {glm::dvec3(mesh.positions[t[0]]), glm::dvec3(mesh.positions[t[1]]),
                               glm::dvec3(mesh.positions[t[2]])};
      glm::dvec3 b[3];
      const auto& g = prepared.weld_group;
      face_area[f] = face_gradient_basis(x, {g[t[0]], g[t[1]], g[t[2]]}, b);
      basis[f] = {b[0], b[1], b[2]};
      for (int c = 0; c < 3; ++c) vertex_faces.push_back({t[c], static_cast<uint32_t>(f)});
    }
    for (std::size_t v = 0; v < n; ++v)
      group_vertices.push_back({prepared.weld_group[v], static_cast<uint32_t>(v)});
  }
  const Adjacency faces_of(prepared.flat_shaded ? 0 : n, vertex_faces);
  const Adjacency vertices_of(prepared.flat_shaded ? 0 : groups, group_vertices);

  // Reused per target, per morph point (the copies of a welded point that the target moves
  // alike, named by the first of them: copies it tears apart, such as lips welded at rest, each
  // get the gradient of their own faces): the summed area-weighted gradients (3x3: G x is the
  // delta's derivative along x) and face areas; which faces are done, the vertices that change.
  std::vector<glm::dmat3> point_gradient(prepared.flat_shaded ? 0 : n, glm::dmat3(0.0));
  std::vector<double> point_area(point_gradient.size(), 0.0);
  std::vector<uint8_t> point_touched(point_gradient.size(), 0), face_done(triangles.size(), 0);
  std::vector<uint8_t> in_target(n, 0);
  out.reserve(mesh.morph_targets.size());
  for (std::size_t k = 0; k < mesh.morph_targets.size(); ++k) {
    const MorphTarget& target = mesh.morph_targets[k];
    const std::string label = what + ": morph target " + std::to_string(k);
    check_deltas(target.positions, n, label + " POSITION");
    check_deltas(target.normals, n, label + " NORMAL");
    check_deltas(target.tangents, n, label + " TANGENT");
    std::vector<uint32_t> vertices, touched_points, touched_faces;
    auto mark = [&](uint32_t v) {
      if (!in_target[v]) in_target[v] = 1, vertices.push_back(v);
    };
    // The morph point of vertex v: the first copy of its welded point with its delta.
    const auto point_of = [&](uint32_t v) {
      const uint32_t g = prepared.weld_group[v];
      for (uint32_t e = vertices_of.start[g]; e < vertices_of.start[g + 1]; ++e) {
        const uint32_t u = vertices_of.items[e];
        if (target.positions.empty() || target.positions[u] == target.positions[v]) return u;
      }
      return v;
    };
    for (uint32_t v = 0; v < n; ++v)
      if (nonzero(target.positions, v) ||
          (!prepared.flat_shaded && (nonzero(target.normals, v) || nonzero(target.tangents, v))))
        mark(v);
    // The faces around moved vertices, their gradients into their corners' welded points, and
    // every vertex of those points (its one-ring moves).
    if (!prepared.flat_shaded && !target.positions.empty()) {
      const std::size_t moved = vertices.size();
      for (std::size_t i = 0; i < moved; ++i) {
        if (!nonzero(target.positions, vertices[i])) continue;
        for (uint32_t e = faces_of.start[vertices[i]]; e < faces_of.start[vertices[i] + 1]; ++e) {
          const uint32_t f = faces_of.items[e];
          if (face_done[f] || face_area[f] == 0.0) continue;
          face_done[f] = 1;
          touched_faces.push_back(f);
          glm::dmat3 gradient(0.0);  // column-major: gradient * x = sum_c d_c (basis_c . x)
          for (int c = 0; c < 3; ++c)
            gradient +=
                glm::outerProduct(glm::dvec3(target.positions[triangles[f][c]]), basis[f][c]);
          for (int c = 0; c < 3; ++c) {
            const uint32_t point = point_of(triangles[f][c]);
            point_gradient[point] += face_area[f] * gradient;
            if (!point_touched[point]) point_touched[point] = 1, touched_points.push_back(point);
          }
        }
      }
      // Every copy of a touched point (its one-ring moves), and the point's whole area: the
      // faces of all its copies, moved or not.
      for (uint32_t point : touched_points) {
        const uint32_t g = prepared.weld_group[point];
        for (uint32_t e = vertices_of.start[g]; e < vertices_of.start[g + 1]; ++e) {
          const uint32_t u = vertices_of.items[e];
          if (point_of(u) != point) continue;
          mark(u);
          for (uint32_t fe = faces_of.start[u]; fe < faces_of.start[u + 1]; ++fe)
            point_area[point] += face_area[faces_of.items[fe]];
        }
      }
    }
    std::sort(vertices.begin(), vertices.end());

    PreparedMorphTarget& prepared_target = out.emplace_back();
    prepared_target.vertex = vertices;
    const auto gather = [&](const std::vector<glm::vec3>& deltas, std::vector<glm::vec3>* to) {
      if (deltas.empty()) return;
      to->reserve(vertices.size());
      for (uint32_t v : vertices) to->push_back(deltas[v]);
    };
    gather(target.positions, &prepared_target.position);
    if (prepared_target.position.empty()) prepared_target.position.assign(vertices.size(), {});
    if (!prepared.flat_shaded) {
      gather(target.normals, &prepared_target.normal);
      gather(target.tangents, &prepared_target.tangent);
      prepared_target.d_t1.reserve(vertices.size());
      prepared_target.d_t2.reserve(vertices.size());
      for (uint32_t v : vertices) {
        const uint32_t point = point_of(v);
        glm::dmat3 gradient(0.0);
        if (point_touched[point] && point_area[point] > 0.0)
          gradient = point_gradient[point] / point_area[point];
        const TangentFrame frame =
            tangent_frame(glm::vec3(prepared.nx[v], prepared.ny[v], prepared.nz[v]));
        prepared_target.d_t1.push_back(glm::vec3(gradient * glm::dvec3(frame.t1)));
        prepared_target.d_t2.push_back(glm::vec3(gradient * glm::dvec3(frame.t2)));
      }
    }
    for (uint32_t v : vertices) in_target[v] = 0;
    for (uint32_t point : touched_points)
      point_gradient[point] = glm::dmat3(0.0), point_area[point] = 0.0, point_touched[point] = 0;
    for (uint32_t f : touched_faces) face_done[f] = 0;
  }
  return out;
}

bool morph_active(const std::vector<PreparedMorphTarget>& targets, std::span<const float> weights) {
  for (std::size_t k = 0; k < targets.size() && k < weights.size(); ++k)
    if (weights[k] != 0.0f && !targets[k].vertex.empty()) return true;
  return false;
}

MorphedRest morph_rest(const PreparedMesh& prepared, std::span<const float> weights) {
  MorphedRest out;
  const std::size_t n = prepared.vertex_count;
  out.x = prepared.x, out.y = prepared.y, out.z = prepared.z;
  out.nx = prepared.nx, out.ny = prepared.ny, out.nz = prepared.nz;
  out.tangent_c = prepared.tangent_c, out.tangent_s = prepared.tangent_s;
  // Region slot of each vertex (-1: outside), and the rest tangents t + sum m dt of the region.
  std::vector<int32_t> slot(n, -1);
  std::vector<glm::vec3> tangent;
  std::vector<uint8_t> frame_changed;
  const bool frames = !prepared.tangent_c.empty() && !prepared.flat_shaded;
  for (std::size_t k = 0; k < prepared.morph_targets.size() && k < weights.size(); ++k) {
    const float m = weights[k];
    const PreparedMorphTarget& target = prepared.morph_targets[k];
    if (m == 0.0f) continue;
    for (std::size_t i = 0; i < target.vertex.size(); ++i) {
      const uint32_t v = target.vertex[i];
      out.x[v] += m * target.position[i].x;
      out.y[v] += m * target.position[i].y;
      out.z[v] += m * target.position[i].z;
      if (prepared.flat_shaded) continue;
      if (slot[v] < 0) {
        slot[v] = static_cast<int32_t>(out.region.size());
        out.region.push_back(v);
        out.dt1.push_back(glm::vec3(0.0f)), out.dt2.push_back(glm::vec3(0.0f));
        frame_changed.push_back(0);
        const TangentFrame frame = tangent_frame({prepared.nx[v], prepared.ny[v], prepared.nz[v]});
        tangent.push_back(frames ? frame_vector(frame, prepared.tangent_c[v], prepared.tangent_s[v])
                                 : glm::vec3(0.0f));
      }
      const int32_t s = slot[v];
      out.dt1[s] += m * target.d_t1[i];
      out.dt2[s] += m * target.d_t2[i];
      if (!target.normal.empty()) {
        out.nx[v] += m * target.normal[i].x;
        out.ny[v] += m * target.normal[i].y;
        out.nz[v] += m * target.normal[i].z;
        frame_changed[s] = 1;
      }
      if (!target.tangent.empty()) tangent[s] += m * target.tangent[i], frame_changed[s] = 1;
    }
  }
  // The region in ascending order (the order SkinningJob reads), with its sums.
  std::vector<std::size_t> order(out.region.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return out.region[a] < out.region[b]; });
  MorphedRest sorted;
  for (std::size_t i : order) {
    const uint32_t v = out.region[i];
    sorted.region.push_back(v);
    sorted.dt1.push_back(out.dt1[i]), sorted.dt2.push_back(out.dt2[i]);
    if (!frame_changed[i]) continue;
    const glm::vec3 rest_normal(prepared.nx[v], prepared.ny[v], prepared.nz[v]);
    glm::vec3 normal(out.nx[v], out.ny[v], out.nz[v]);
    const float length = glm::length(normal);
    normal = length > 0.0f && std::isfinite(length) ? normal / length : rest_normal;
    out.nx[v] = normal.x, out.ny[v] = normal.y, out.nz[v] = normal.z;
    if (!frames) continue;
    // The blended tangent against the blended normal, in that normal's frame.
    const glm::vec3 in_plane = tangent[i] - glm::dot(tangent[i], normal) * normal;
    const float in_plane_length = glm::length(in_plane);
    const TangentFrame frame = tangent_frame(normal);
    if (in_plane_length > 1e-6f * glm::length(tangent[i]) && std::isfinite(in_plane_length)) {
      out.tangent_c[v] = glm::dot(in_plane, frame.t1) / in_plane_length;
      out.tangent_s[v] = glm::dot(in_plane, frame.t2) / in_plane_length;
    } else {
      out.tangent_c[v] = 1.0f, out.tangent_s[v] = 0.0f;
    }
  }
  out.region = std::move(sorted.region);
  out.dt1 = std::move(sorted.dt1);
  out.dt2 = std::move(sorted.dt2);
  return out;
}

glm::vec3 morphed_surface_normal(const PreparedMesh& prepared, const MorphedRest& morphed,
                                 std::size_t i) {
  const uint32_t v = morphed.region[i];
  const glm::vec3 rest_normal(prepared.nx[v], prepared.ny[v], prepared.nz[v]);
  const TangentFrame frame = tangent_frame(rest_normal);
  const glm::vec3 normal = glm::cross(frame.t1 + morphed.dt1[i], frame.t2 + morphed.dt2[i]);
  const float length = glm::length(normal);
  return length > 0.0f && std::isfinite(length) ? normal / length : rest_normal;
}

std::vector<NodeMorphWeights> morph_weights_at(const Character& character, int animation,
                                               double time) {
  const std::vector<std::vector<float>> weights = sample_morph_weights(character, animation, time);
  std::vector<NodeMorphWeights> out;
  for (std::size_t n = 0; n < character.nodes.size(); ++n) {
    if (weights[n].empty()) continue;
    const Node& node = character.nodes[n];
    NodeMorphWeights entry{static_cast<int>(n), node.name, node.morph_target_names, weights[n]};
    entry.target_names.resize(entry.weights.size());
    out.push_back(std::move(entry));
  }
  return out;
}

std::string morph_weights_text(const std::vector<NodeMorphWeights>& weights,
                               std::size_t max_targets) {
  std::string text;
  for (const NodeMorphWeights& node : weights) {
    text += (text.empty() ? "" : "; ") +
            (node.node_name.empty() ? "node " + std::to_string(node.node) : node.node_name) + ":";
    for (std::size_t k = 0; k < node.weights.size() && k < max_targets; ++k) {
      char value[32];
      std::snprintf(value, sizeof value, "%.3g", node.weights[k]);
      const std::string& name = node.target_names[k];
      text += std::string(k == 0 ? " " : ", ") + (name.empty() ? "#" + std::to_string(k) : name) +
              " " + value;
    }
    if (node.weights.size() > max_targets)
      text += " ... (" + std::to_string(node.weights.size() - max_targets) + " more)";
  }
  return text;
}

std::vector<double> morph_normal_errors(const PreparedMesh& prepared, const MorphedRest& morphed) {
  std::vector<double> angles;
  angles.reserve(morphed.region.size());
  for (std::size_t i = 0; i < morphed.region.size(); ++i) {
    const uint32_t v = morphed.region[i];
    const glm::vec3 blended(morphed.nx[v], morphed.ny[v], morphed.nz[v]);
    angles.push_back(angle_degrees(glm::dvec3(blended),
                                   glm::dvec3(morphed_surface_normal(prepared, morphed, i))));
  }
  return angles;
}

}  // namespace skinray
