#include "skinning/rest_preparation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "skinning/welding.h"

namespace skinray {
namespace {

// A triangle is degenerate when its doubled area |c| is below float resolution relative to its
// longest edge: its normal and weight gradient would be noise (skinning/README.md: contributes
// nothing).
bool degenerate(const glm::dvec3& cross, double max_edge2) {
  return !(glm::length(cross) > 1e-7 * max_edge2);
}

// Doubled-area normal c = (x1 - x0) x (x2 - x0) and the longest squared edge.
struct FaceGeometry {
  glm::dvec3 cross;
  double max_edge2;
};

FaceGeometry face_geometry(const glm::dvec3& x0, const glm::dvec3& x1, const glm::dvec3& x2) {
  const glm::dvec3 e0 = x2 - x1, e1 = x0 - x2, e2 = x1 - x0;
  return {glm::cross(e2, -e1), std::max({glm::dot(e0, e0), glm::dot(e1, e1), glm::dot(e2, e2)})};
}

bool finite(glm::vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void validate(const RestMesh& mesh, const PrepareOptions& options, const std::string& what) {
  const std::size_t n = mesh.positions.size();
  if (options.max_influences < 1 || options.max_influences > kMaxInfluences)
    throw InputError(what + ": influence cap " + std::to_string(options.max_influences) +
                     " is outside 1.." + std::to_string(kMaxInfluences));
  if (!(options.weld_epsilon >= 0.0f) || !std::isfinite(options.weld_epsilon))
    throw InputError(what + ": weld epsilon must be a finite value >= 0");
  if (mesh.influences_per_vertex < 0 || mesh.influences_per_vertex > kMaxInfluences)
    throw InputError(what + ": " + std::to_string(mesh.influences_per_vertex) +
                     " influences per vertex (at most " + std::to_string(kMaxInfluences) + ")");
  if (!mesh.normals.empty() && mesh.normals.size() != n)
    throw InputError(what + ": " + std::to_string(mesh.normals.size()) + " normals for " +
                     std::to_string(n) + " vertices");
  if (!mesh.tangents.empty() && mesh.tangents.size() != n)
    throw InputError(what + ": " + std::to_string(mesh.tangents.size()) + " tangents for " +
                     std::to_string(n) + " vertices");
  const std::size_t slots = n * static_cast<std::size_t>(mesh.influences_per_vertex);
  if (mesh.joints.size() != slots || mesh.weights.size() != slots)
    throw InputError(what + ": joints/weights arrays do not match " + std::to_string(n) +
                     " vertices x " + std::to_string(mesh.influences_per_vertex) + " influences");
  for (std::size_t v = 0; v < n; ++v) {
    if (!finite(mesh.positions[v]))
      throw InputError(what + ": vertex " + std::to_string(v) + " has a non-finite position");
    if (!mesh.normals.empty() && !finite(mesh.normals[v]))
      throw InputError(what + ": vertex " + std::to_string(v) + " has a non-finite normal");
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c)
      if (mesh.triangles[t][c] >= n)
        throw InputError(what + ": triangle " + std::to_string(t) + " uses vertex " +
                         std::to_string(mesh.triangles[t][c]) + " of " + std::to_string(n));
}

// Per welded group: area-weighted average of the incident faces' weight gradients, per joint.
struct GroupGradients {
  std::vector<std::vector<std::pair<uint16_t, glm::dvec3>>> per_group;
  std::vector<double> area;  // summed area of the valid incident faces
};

GroupGradients group_gradients(const RestMesh& mesh,
                               const std::vector<std::vector<Influence>>& infl,
                               const std::vector<uint32_t>& group, std::size_t group_count,
                               std::size_t* degenerate_count) {
  GroupGradients out;
  out.per_group.resize(group_count);
  out.area.assign(group_count, 0.0);
  for (const glm::uvec3& tri : mesh.triangles) {
    const glm::dvec3 x[3] = {glm::dvec3(mesh.positions[tri[0]]), glm::dvec3(mesh.positions[tri[1]]),
                             glm::dvec3(mesh.positions[tri[2]])};
    glm::dvec3 basis[3];
    const double area =
        face_gradient_basis(x, {group[tri[0]], group[tri[1]], group[tri[2]]}, basis);
    if (area == 0.0) {
      ++*degenerate_count;
      continue;
    }
    uint16_t joints[3 * kMaxInfluences];
    int joint_count = 0;
    for (int c = 0; c < 3; ++c)
      for (const Influence& i : infl[tri[c]])
        if (std::find(joints, joints + joint_count, i.joint) == joints + joint_count)
          joints[joint_count++] = i.joint;
    for (int c = 0; c < 3; ++c) out.area[group[tri[c]]] += area;
    for (int j = 0; j < joint_count; ++j) {
      glm::dvec3 grad(0.0);
      for (int k = 0; k < 3; ++k)
        for (const Influence& i : infl[tri[k]])
          if (i.joint == joints[j]) grad += i.weight * basis[k];
      for (int c = 0; c < 3; ++c) {
        auto& list = out.per_group[group[tri[c]]];
        auto it = std::find_if(list.begin(), list.end(),
                               [&](const auto& e) { return e.first == joints[j]; });
        if (it == list.end())
          list.push_back({joints[j], area * grad});
        else
          it->second += area * grad;
      }
    }
  }
  for (std::size_t g = 0; g < group_count; ++g)
    if (out.area[g] > 0.0)
      for (auto& e : out.per_group[g]) e.second /= out.area[g];
  return out;
}

}  // namespace

double face_gradient_basis(const glm::dvec3 (&x)[3], const std::array<uint32_t, 3>& groups,
                           glm::dvec3 (&basis)[3]) {
  const FaceGeometry f = face_geometry(x[0], x[1], x[2]);
  if (degenerate(f.cross, f.max_edge2) || groups[0] == groups[1] || groups[1] == groups[2] ||
      groups[0] == groups[2])
    return 0.0;
  const glm::dvec3& cross = f.cross;
  const double area2 = glm::dot(cross, cross);  // (2A)^2
  // n_f x e_k / (2A) = c x e_k / |c|^2, with e_k the edge opposite corner k.
  for (int k = 0; k < 3; ++k) basis[k] = glm::cross(cross, x[(k + 2) % 3] - x[(k + 1) % 3]) / area2;
  return 0.5 * std::sqrt(area2);
}

bool degenerate_triangle(const glm::dvec3& x0, const glm::dvec3& x1, const glm::dvec3& x2) {
  const FaceGeometry f = face_geometry(x0, x1, x2);
  return degenerate(f.cross, f.max_edge2);
}

std::vector<std::vector<Influence>> normalized_influences(const RestMesh& mesh,
                                                          const std::string& what,
                                                          std::size_t* renormalized) {
  const std::size_t n = mesh.positions.size();
  const int k_in = mesh.influences_per_vertex;
  std::vector<std::vector<Influence>> out(n);
  for (std::size_t v = 0; v < n; ++v) {
    std::vector<Influence>& list = out[v];
    if (k_in == 0) {
      list.push_back({0, 1.0});
      continue;
    }
    double sum = 0.0;
    for (int k = 0; k < k_in; ++k) {
      const float w = mesh.weights[v * k_in + k];
      if (!std::isfinite(w) || w < 0.0f)
        throw InputError(what + ": vertex " + std::to_string(v) + " has an invalid weight (" +
                         std::to_string(w) + ")");
      if (w == 0.0f) continue;
      const uint16_t j = mesh.joints[v * k_in + k];
      auto it =
          std::find_if(list.begin(), list.end(), [j](const Influence& i) { return i.joint == j; });
      if (it != list.end())
        it->weight += w;  // the same joint twice: one influence
      else
        list.push_back({j, w});
      sum += w;
    }
    if (!(sum > 0.0))
      throw InputError(what + ": vertex " + std::to_string(v) + " has weights that are all zero");
    if (std::abs(sum - 1.0) > 1e-6 && renormalized) ++*renormalized;
    for (Influence& i : list) i.weight /= sum;
    std::sort(list.begin(), list.end(),
              [](const Influence& a, const Influence& b) { return a.joint < b.joint; });
  }
  return out;
}

std::size_t area_weighted_normals(const float* x, const float* y, const float* z,
                                  std::size_t vertex_count,
                                  const std::vector<glm::uvec3>& triangles,
                                  const std::vector<uint32_t>& weld_group,
                                  std::size_t weld_group_count, const float* fallback_x,
                                  const float* fallback_y, const float* fallback_z, float* out_x,
                                  float* out_y, float* out_z) {
  // |c| = 2A, so summing c weights each face by its area.
  std::vector<glm::dvec3> sum(weld_group_count, glm::dvec3(0.0));
  for (const glm::uvec3& t : triangles) {
    const glm::dvec3 p0(x[t[0]], y[t[0]], z[t[0]]), p1(x[t[1]], y[t[1]], z[t[1]]),
        p2(x[t[2]], y[t[2]], z[t[2]]);
    const FaceGeometry f = face_geometry(p0, p1, p2);
    if (degenerate(f.cross, f.max_edge2)) continue;
    for (int c = 0; c < 3; ++c) sum[weld_group[t[c]]] += f.cross;
  }
  std::size_t fallbacks = 0;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    glm::dvec3 n = sum[weld_group[v]];
    double len = glm::length(n);
    if (!(len > 0.0) || !std::isfinite(len)) {
      ++fallbacks;
      n = fallback_x ? glm::dvec3(fallback_x[v], fallback_y[v], fallback_z[v]) : glm::dvec3(0.0);
      len = glm::length(n);
      if (!(len > 0.0) || !std::isfinite(len)) n = glm::dvec3(0.0, 0.0, 1.0), len = 1.0;
    }
    n /= len;
    out_x[v] = static_cast<float>(n.x);
    out_y[v] = static_cast<float>(n.y);
    out_z[v] = static_cast<float>(n.z);
  }
  return fallbacks;
}

RestMesh split_shared_vertices(const RestMesh& mesh, std::vector<uint32_t>* source_vertex) {
  RestMesh out = mesh;
  std::vector<uint8_t> used(mesh.positions.size(), 0);
  for (glm::uvec3& t : out.triangles)
    for (int c = 0; c < 3; ++c) {
      const std::size_t v = t[c];
      if (!used.at(v)) {
        used[v] = 1;
        continue;
      }
      if (source_vertex) source_vertex->push_back(static_cast<uint32_t>(v));
      t[c] = out.append_copy(static_cast<uint32_t>(v));
    }
  return out;
}

PreparedMesh prepare_rest_mesh(const RestMesh& input, const PrepareOptions& options,
                               const std::string& what, bool flat_shaded) {
  validate(input, options, what);
  PreparedMesh out;
  PrepareReport& report = out.report;
  report.input_vertices = input.positions.size();

  // Flat: every triangle corner is its own vertex, so that its normal can be the face's. Most
  // such files are not indexed, and keep their layout.
  RestMesh split;
  if (flat_shaded) {
    std::vector<uint32_t> copies;
    split = split_shared_vertices(input, &copies);
    if (!copies.empty()) {
      out.source_vertex.resize(input.positions.size());
      for (std::size_t v = 0; v < input.positions.size(); ++v)
        out.source_vertex[v] = static_cast<uint32_t>(v);
      out.source_vertex.insert(out.source_vertex.end(), copies.begin(), copies.end());
    }
  }
  const RestMesh& mesh = out.source_vertex.empty() ? input : split;
  const std::size_t n = mesh.positions.size();
  out.vertex_count = n;
  out.triangles = mesh.triangles;
  out.flat_shaded = flat_shaded;
  report.flat_shaded = flat_shaded;

  const auto infl = normalized_influences(mesh, what, &report.renormalized_weights);
  if (flat_shaded) {  // nothing welds: each vertex is one corner of one face
    out.weld_group.resize(n);
    for (std::size_t v = 0; v < n; ++v) out.weld_group[v] = static_cast<uint32_t>(v);
    out.weld_group_count = n;
  } else {
    WeldResult weld = weld_vertices(mesh.positions, infl, options.weld_epsilon);
    out.weld_group = std::move(weld.group);
    out.weld_group_count = weld.group_count;
  }
  report.welded_groups = out.weld_group_count;

  out.x.resize(n), out.y.resize(n), out.z.resize(n);
  for (std::size_t v = 0; v < n; ++v)
    out.x[v] = mesh.positions[v].x, out.y[v] = mesh.positions[v].y, out.z[v] = mesh.positions[v].z;

  // Rest normals: the file's where present (and non-zero), else the face average.
  std::vector<float> fx(n), fy(n), fz(n);  // authored normals, fallback for isolated points
  const bool authored = !mesh.normals.empty() && !flat_shaded;  // flat: the face's normal
  for (std::size_t v = 0; authored && v < n; ++v)
    fx[v] = mesh.normals[v].x, fy[v] = mesh.normals[v].y, fz[v] = mesh.normals[v].z;
  std::vector<float> ax(n), ay(n), az(n);  // face-averaged normals
  area_weighted_normals(out.x.data(), out.y.data(), out.z.data(), n, mesh.triangles, out.weld_group,
                        out.weld_group_count, authored ? fx.data() : nullptr,
                        authored ? fy.data() : nullptr, authored ? fz.data() : nullptr, ax.data(),
                        ay.data(), az.data());
  report.normals_computed = !authored;

  std::size_t degenerate_count = 0;
  const GroupGradients grads =
      group_gradients(mesh, infl, out.weld_group, out.weld_group_count, &degenerate_count);
  report.degenerate_triangles = degenerate_count;

  out.nx.resize(n), out.ny.resize(n), out.nz.resize(n);
  out.smooth.assign(n, 0);
  const double cos_hard = std::cos(glm::radians(static_cast<double>(options.hard_edge_degrees)));
  for (std::size_t v = 0; v < n; ++v) {
    const bool isolated = !(grads.area[out.weld_group[v]] > 0.0);
    glm::dvec3 face(ax[v], ay[v], az[v]);
    glm::dvec3 normal = face;
    if (authored) {
      const glm::dvec3 a(fx[v], fy[v], fz[v]);
      if (glm::length(a) > 0.0) normal = glm::normalize(a);
    }
    if (isolated) {
      ++report.isolated_vertices;
    } else if (glm::dot(normal, face) >= cos_hard) {
      out.smooth[v] = 1;
    } else {
      ++report.hard_edge_vertices;
    }
    out.nx[v] = static_cast<float>(normal.x);
    out.ny[v] = static_cast<float>(normal.y);
    out.nz[v] = static_cast<float>(normal.z);
  }

  // Extended influence lists: the vertex's own weights plus zero-weight joints of the one-ring
  // (non-zero gradient). Ordered by weight, then gradient; the cap drops zero-weight entries
  // with the smallest gradients first, and weighted ones (smallest weight) only when the cap
  // is below the file's influence count, renormalizing the rest.
  struct Entry {
    uint16_t joint;
    double weight;
    glm::dvec3 gradient;
  };
  std::vector<std::vector<Entry>> lists(n);
  int slots = 1;
  const bool rigid = mesh.influences_per_vertex == 0;
  const std::vector<std::pair<uint16_t, glm::dvec3>> no_gradients;
  for (std::size_t v = 0; v < n; ++v) {
    const glm::dvec3 nrm(out.nx[v], out.ny[v], out.nz[v]);
    // A rigid part has no weight field: its single slot keeps g = 0 exactly.
    const auto& group_list = rigid ? no_gradients : grads.per_group[out.weld_group[v]];
    std::vector<Entry>& list = lists[v];
    for (const Influence& i : infl[v]) list.push_back({i.joint, i.weight, glm::dvec3(0.0)});
    for (const auto& [joint, g] : group_list) {
      const glm::dvec3 projected = g - glm::dot(g, nrm) * nrm;
      auto it = std::find_if(list.begin(), list.end(),
                             [j = joint](const Entry& e) { return e.joint == j; });
      if (it != list.end())
        it->gradient = projected;
      else if (glm::length(projected) > 0.0)
        list.push_back({joint, 0.0, projected});
    }
    std::sort(list.begin(), list.end(), [](const Entry& a, const Entry& b) {
      if (a.weight != b.weight) return a.weight > b.weight;
      return glm::length(a.gradient) > glm::length(b.gradient);
    });
    if (list.size() > static_cast<std::size_t>(options.max_influences)) {
      ++report.capped_vertices;
      double dropped_weight = 0.0;
      for (std::size_t e = options.max_influences; e < list.size(); ++e) {
        const double g = glm::length(list[e].gradient);
        report.dropped_gradient_max = std::max(report.dropped_gradient_max, g);
        report.dropped_gradient_sum += g;
        dropped_weight += list[e].weight;
      }
      list.resize(options.max_influences);
      // The kept weights w / K, K = 1 - dropped: their derivatives are (dw - (w / K) dK) / K;
      // the loop subtracts the (w / K) dK part (the capped lists' `- sa * p` term), so the
      // stored gradients are dw / K.
      if (dropped_weight > 0.0)
        for (Entry& e : list) e.weight /= 1.0 - dropped_weight, e.gradient /= 1.0 - dropped_weight;
    }
    slots = std::max(slots, static_cast<int>(list.size()));
  }

  out.influence_count = slots;
  report.influence_count = slots;
  // Every list whole: each vertex's gradients sum to zero (those of each face do, over the
  // joints of its corners, because the corners' weights sum to 1 and its basis vectors to 0;
  // the projection on the tangent plane is linear), so the last slot's is implied. Isolated
  // and rigid vertices (g = 0) and short lists (zero slots at the end) hold it too.
  out.implied_last_gradient = report.capped_vertices == 0;
  const std::size_t total = static_cast<std::size_t>(slots) * n;
  const std::size_t gradient_total = static_cast<std::size_t>(out.gradient_slots()) * n;
  out.joint.assign(total, 0);
  out.weight.assign(total, 0.0f);
  out.grad_t1.assign(gradient_total, 0.0f);
  out.grad_t2.assign(gradient_total, 0.0f);
  if (!mesh.tangents.empty()) {
    out.tangent_c.resize(n), out.tangent_s.resize(n), out.tangent_w.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
      const glm::dvec3 normal(out.nx[v], out.ny[v], out.nz[v]);
      const TangentFrame frame = tangent_frame(glm::vec3(normal));
      const glm::dvec3 t(mesh.tangents[v]);
      const glm::dvec3 in_plane = t - glm::dot(t, normal) * normal;  // Gram-Schmidt
      const double length = glm::length(in_plane);
      if (!(length > 1e-6 * glm::length(t)) || !std::isfinite(length)) {
        ++report.degenerate_tangents;
        out.tangent_c[v] = 1.0f, out.tangent_s[v] = 0.0f, out.tangent_w[v] = 1.0f;
        continue;
      }
      out.tangent_c[v] = static_cast<float>(glm::dot(in_plane, glm::dvec3(frame.t1)) / length);
      out.tangent_s[v] = static_cast<float>(glm::dot(in_plane, glm::dvec3(frame.t2)) / length);
      out.tangent_w[v] = mesh.tangents[v].w < 0.0f ? -1.0f : 1.0f;
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    const TangentFrame frame = tangent_frame(glm::vec3(out.nx[v], out.ny[v], out.nz[v]));
    const glm::dvec3 t1(frame.t1), t2(frame.t2);
    for (std::size_t k = 0; k < lists[v].size(); ++k) {
      const Entry& e = lists[v][k];
      const std::size_t s = k * n + v;
      out.joint[s] = e.joint;
      out.weight[s] = static_cast<float>(e.weight);
      if (s >= gradient_total) continue;  // the implied slot
      out.grad_t1[s] = static_cast<float>(glm::dot(e.gradient, t1));
      out.grad_t2[s] = static_cast<float>(glm::dot(e.gradient, t2));
    }
  }
  out.morph_targets = prepare_morph_targets(mesh, out, what);
  return out;
}

glm::vec2 slot_gradient(const PreparedMesh& mesh, int k, std::size_t v) {
  const std::size_t n = mesh.vertex_count;
  if (k < mesh.gradient_slots()) return {mesh.grad_t1[k * n + v], mesh.grad_t2[k * n + v]};
  float a = 0.0f, b = 0.0f;
  for (int i = 0; i < k; ++i) a += mesh.grad_t1[i * n + v], b += mesh.grad_t2[i * n + v];
  return {-a, -b};
}

void PrepareTotals::add(const PrepareReport& r) {
  ++parts;
  computed_normal_parts += r.normals_computed;
  flat_shaded_parts += r.flat_shaded;
  sum.input_vertices += r.input_vertices;
  sum.welded_groups += r.welded_groups;
  sum.renormalized_weights += r.renormalized_weights;
  sum.degenerate_triangles += r.degenerate_triangles;
  sum.isolated_vertices += r.isolated_vertices;
  sum.capped_vertices += r.capped_vertices;
  sum.dropped_gradient_max = std::max(sum.dropped_gradient_max, r.dropped_gradient_max);
  sum.dropped_gradient_sum += r.dropped_gradient_sum;
  sum.hard_edge_vertices += r.hard_edge_vertices;
  sum.degenerate_tangents += r.degenerate_tangents;
  sum.influence_count = std::max(sum.influence_count, r.influence_count);
}

}  // namespace skinray
