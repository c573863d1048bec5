#include "scenes/limit_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <utility>

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

namespace skinray {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

// PrimvarRefiner's primvar interface, used to record the limit masks themselves rather than
// apply them to one primvar: the source "value" of a vertex is its index, and a destination
// collects (vertex, weight) pairs. The masks then apply to positions and to every joint's
// weight alike.
struct VertexRef {
  int vertex;
};
struct VertexRefs {
  VertexRef operator[](int i) const { return {i}; }
};
struct Mask {
  std::vector<std::pair<int, double>> entries;
  void Clear() { entries.clear(); }
  void AddWithWeight(VertexRef v, double weight) { entries.emplace_back(v.vertex, weight); }
};

// One joint's limit weight and its derivatives along the two limit tangents.
struct LimitInfluence {
  uint16_t joint = 0;
  double w = 0, du = 0, dv = 0;
  double a = 0, b = 0;  // surface gradient . t1, . t2
};

// The welded mesh that OpenSubdiv refines: one vertex per weld group, the triangles whose
// three groups differ.
struct WeldedTopology {
  std::vector<glm::dvec3> position;         // per group
  std::vector<int> first_vertex;            // a prepared vertex of each group
  std::vector<int> face_vertices;           // 3 per kept triangle, group indices
  std::vector<uint8_t> degenerate;          // per group: on a zero-area or collapsed face, or
                                            // isolated (on no kept face)
  std::vector<int> crease_pairs;            // group pairs of the hard edges
  std::vector<uint8_t> creased;             // per group: on a hard edge
  std::vector<glm::dvec3> face_normal_sum;  // per group: sum of incident face cross products
  int max_valence = 0;                      // most kept faces on one group
};

// OpenSubdiv reports through process-wide callbacks that print to standard output by default;
// skinray's standard output may be JSON, so its messages go to standard error. The conditions
// it reports (no faces, valence above its limit) are checked before it runs.
void route_opensubdiv_messages() {
  static std::once_flag once;
  std::call_once(once, [] {
    Far::SetErrorCallback([](Far::ErrorType, const char* message) {
      std::fprintf(stderr, "skinray: OpenSubdiv: %s\n", message);
    });
    Far::SetWarningCallback(
        [](const char* message) { std::fprintf(stderr, "skinray: OpenSubdiv: %s\n", message); });
  });
}

// OpenSubdiv's limit on the faces around one vertex.
constexpr int kMaxValence = 65535;

// `hard_edge_degrees` < 0: no creases.
WeldedTopology welded_topology(const PreparedMesh& prepared, double hard_edge_degrees) {
  WeldedTopology t;
  const std::size_t groups = prepared.weld_group_count;
  t.position.assign(groups, glm::dvec3(0.0));
  t.first_vertex.assign(groups, -1);
  t.degenerate.assign(groups, 0);
  t.creased.assign(groups, 0);
  t.face_normal_sum.assign(groups, glm::dvec3(0.0));
  for (std::size_t v = prepared.vertex_count; v-- > 0;) {
    const uint32_t g = prepared.weld_group[v];
    t.first_vertex[g] = static_cast<int>(v);
    t.position[g] = glm::dvec3(prepared.x[v], prepared.y[v], prepared.z[v]);
  }
  // Each welded edge's faces, with the prepared vertices they use at its two ends.
  struct EdgeUse {
    uint32_t vertex_lo, vertex_hi;
  };
  std::map<std::pair<uint32_t, uint32_t>, std::vector<EdgeUse>> edges;
  for (const glm::uvec3& tri : prepared.triangles) {
    const uint32_t g[3] = {prepared.weld_group[tri[0]], prepared.weld_group[tri[1]],
                           prepared.weld_group[tri[2]]};
    if (g[0] == g[1] || g[1] == g[2] || g[0] == g[2]) {
      for (uint32_t k : g) t.degenerate[k] = 1;
      continue;
    }
    const glm::dvec3 cross =
        glm::cross(t.position[g[1]] - t.position[g[0]], t.position[g[2]] - t.position[g[0]]);
    if (degenerate_triangle(t.position[g[0]], t.position[g[1]], t.position[g[2]]))
      for (uint32_t k : g) t.degenerate[k] = 1;
    for (int c = 0; c < 3; ++c) {
      t.face_vertices.push_back(static_cast<int>(g[c]));
      t.face_normal_sum[g[c]] += cross;
      const int d = (c + 1) % 3;
      const bool ordered = g[c] < g[d];
      edges[ordered ? std::pair(g[c], g[d]) : std::pair(g[d], g[c])].push_back(
          ordered ? EdgeUse{tri[c], tri[d]} : EdgeUse{tri[d], tri[c]});
    }
  }
  std::vector<int> valence(groups, 0);
  for (int g : t.face_vertices) t.max_valence = std::max(t.max_valence, ++valence[g]);
  for (std::size_t g = 0; g < groups; ++g)
    if (valence[g] == 0) t.degenerate[g] = 1;  // isolated
  // Hard edges: the two faces of an edge use copies of an end vertex whose normals differ.
  const double cos_hard = std::cos(glm::radians(hard_edge_degrees));
  auto normal = [&](uint32_t v) {
    return glm::dvec3(prepared.nx[v], prepared.ny[v], prepared.nz[v]);
  };
  for (const auto& [edge, uses] : edges) {
    if (uses.size() != 2 || hard_edge_degrees < 0.0) continue;  // boundaries, non-manifold edges
    if (glm::dot(normal(uses[0].vertex_lo), normal(uses[1].vertex_lo)) < cos_hard ||
        glm::dot(normal(uses[0].vertex_hi), normal(uses[1].vertex_hi)) < cos_hard) {
      t.crease_pairs.push_back(static_cast<int>(edge.first));
      t.crease_pairs.push_back(static_cast<int>(edge.second));
      t.creased[edge.first] = t.creased[edge.second] = 1;
    }
  }
  return t;
}

// The normalized influences of every weld group, from the file's lists (no cap): those of its
// first vertex (welding joins vertices with the same influences).
std::vector<std::vector<Influence>> group_influences(const RestMesh& mesh, bool rigid,
                                                     const std::vector<int>& first_vertex) {
  std::vector<std::vector<Influence>> out(first_vertex.size(), {Influence{0, 1.0}});
  if (rigid || mesh.influences_per_vertex == 0) return out;
  const std::vector<std::vector<Influence>> per_vertex = normalized_influences(mesh, "limit");
  for (std::size_t g = 0; g < out.size(); ++g)
    if (first_vertex[g] >= 0) out[g] = per_vertex[static_cast<std::size_t>(first_vertex[g])];
  return out;
}

glm::dvec3 masked_sum(const Mask& mask, const std::vector<glm::dvec3>& values) {
  glm::dvec3 sum(0.0);
  for (const auto& [vertex, weight] : mask.entries) sum += weight * values[vertex];
  return sum;
}

}  // namespace

PreparedMesh limit_rest_mesh(const RestMesh& mesh, bool rigid, const PreparedMesh& prepared,
                             const PrepareOptions& options, const LimitOptions& limit_options,
                             LimitSurfaceReport& report) {
  // A prepared vertex of a smooth part is the input vertex of the same index.
  if (prepared.flat_shaded || prepared.vertex_count != mesh.positions.size())
    throw std::invalid_argument("limit_rest_mesh: the part is flat shaded or not the mesh's");
  const WeldedTopology topology =
      welded_topology(prepared, limit_options.hard_edge_creases ? options.hard_edge_degrees : -1.0);
  const int group_count = static_cast<int>(prepared.weld_group_count);
  const int face_count = static_cast<int>(topology.face_vertices.size() / 3);
  const std::vector<int> vertices_per_face(face_count, 3);
  const std::vector<float> crease_sharpness(topology.crease_pairs.size() / 2,
                                            Sdc::Crease::SHARPNESS_INFINITE);

  Far::TopologyDescriptor descriptor;
  descriptor.numVertices = group_count;
  descriptor.numFaces = face_count;
  descriptor.numVertsPerFace = vertices_per_face.data();
  descriptor.vertIndicesPerFace = topology.face_vertices.data();
  descriptor.numCreases = static_cast<int>(crease_sharpness.size());
  descriptor.creaseVertexIndexPairs = topology.crease_pairs.data();
  descriptor.creaseWeights = crease_sharpness.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner;
  if (face_count > 0 && topology.max_valence <= kMaxValence) {
    route_opensubdiv_messages();
    refiner.reset(Factory::Create(descriptor, Factory::Options(Sdc::SCHEME_LOOP, sdc)));
  }

  // The limit masks at the base level's vertices (no refinement needed: Loop's limit masks at
  // a vertex read its one-ring). A vertex's mask depends on the rules of the vertex and its
  // own edges only, so the creases change the limit at their own vertices alone, which are left
  // out below (two normals meet there); OpenSubdiv is given them for its vertex rules.
  std::vector<Mask> position(group_count), tangent_u(group_count), tangent_v(group_count);
  std::vector<uint8_t> non_manifold(group_count, 0);
  if (refiner) {
    Far::PrimvarRefinerReal<double>(*refiner).Limit(VertexRefs{}, position, tangent_u, tangent_v);
    const Far::TopologyLevel& level = refiner->GetLevel(0);
    for (int g = 0; g < group_count; ++g) non_manifold[g] = level.IsVertexNonManifold(g);
  }
  // Without a refiner (no face, or a vertex on more faces than OpenSubdiv takes) nothing has a
  // limit: every vertex is counted as degenerate below.

  const auto influences = group_influences(mesh, rigid, topology.first_vertex);

  // Per group: the limit frame and the limit influences, or nothing where undefined.
  struct GroupLimit {
    bool defined = false;
    glm::dvec3 p{0.0}, n{0.0};
    std::vector<LimitInfluence> influences;
  };
  std::vector<GroupLimit> limit(group_count);
  std::size_t longest = 0;
  for (int g = 0; g < group_count; ++g) {
    GroupLimit& out = limit[g];
    if (!refiner || topology.first_vertex[g] < 0) continue;
    if (topology.creased[g] || non_manifold[g] || topology.degenerate[g]) continue;
    const glm::dvec3 p = masked_sum(position[g], topology.position);
    const glm::dvec3 pu = masked_sum(tangent_u[g], topology.position);
    const glm::dvec3 pv = masked_sum(tangent_v[g], topology.position);
    const glm::dvec3 cross = glm::cross(pu, pv);
    const double length = glm::length(cross);
    // Nearly parallel tangents would give gradients of no precision in float rest data.
    if (!(length > 1e-5 * glm::length(pu) * glm::length(pv)) || !std::isfinite(length)) continue;
    glm::dvec3 n = cross / length;
    if (glm::dot(n, topology.face_normal_sum[g]) < 0.0) n = -n;  // the mesh's winding
    // The weights' limit values and derivatives, by the same masks.
    std::vector<LimitInfluence>& list = out.influences;
    auto add = [&list, &influences](const Mask& mask, double LimitInfluence::*field) {
      for (const auto& [vertex, weight] : mask.entries)
        for (const Influence& influence : influences[vertex]) {
          auto it = std::find_if(list.begin(), list.end(), [&](const LimitInfluence& i) {
            return i.joint == influence.joint;
          });
          if (it == list.end()) it = list.insert(list.end(), LimitInfluence{influence.joint});
          (*it).*field += weight * influence.weight;
        }
    };
    add(position[g], &LimitInfluence::w);
    add(tangent_u[g], &LimitInfluence::du);
    add(tangent_v[g], &LimitInfluence::dv);
    // The surface gradient g_i (in the tangent plane, g . pu = du, g . pv = dv) in the rest
    // frame of n: with pu = (u1, u2), pv = (v1, v2) in (t1, t2), solve for (a, b).
    const TangentFrame frame = tangent_frame(glm::vec3(n));
    const glm::dvec3 t1(frame.t1), t2(frame.t2);
    const double u1 = glm::dot(pu, t1), u2 = glm::dot(pu, t2);
    const double v1 = glm::dot(pv, t1), v2 = glm::dot(pv, t2);
    const double det = u1 * v2 - u2 * v1;
    for (LimitInfluence& i : list) {
      i.a = (v2 * i.du - u2 * i.dv) / det;
      i.b = (u1 * i.dv - v1 * i.du) / det;
    }
    // Weights first, then gradients, for the cap.
    std::sort(list.begin(), list.end(), [](const LimitInfluence& x, const LimitInfluence& y) {
      if (x.w != y.w) return x.w > y.w;
      return x.a * x.a + x.b * x.b > y.a * y.a + y.b * y.b;
    });
    out.defined = true;
    out.p = p;
    out.n = n;
    longest = std::max(longest, list.size());
  }

  const std::size_t n = prepared.vertex_count;
  const int coarse_k = prepared.influence_count;
  const int k_count = std::max<int>(coarse_k, std::min<std::size_t>(longest, kMaxInfluences));
  PreparedMesh out;
  out.vertex_count = n;
  out.x.resize(n), out.y.resize(n), out.z.resize(n);
  out.nx.resize(n), out.ny.resize(n), out.nz.resize(n);
  out.influence_count = k_count;
  out.joint.assign(n * k_count, 0);
  out.weight.assign(n * k_count, 0.0f);
  out.grad_t1.assign(n * k_count, 0.0f);
  out.grad_t2.assign(n * k_count, 0.0f);
  out.implied_last_gradient = false;  // a capped list's gradients do not sum to zero
  out.triangles = prepared.triangles;
  out.weld_group = prepared.weld_group;
  out.weld_group_count = prepared.weld_group_count;
  out.smooth.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    const GroupLimit& g = limit[prepared.weld_group[v]];
    if (!g.defined) {  // the coarse vertex's own row: its reference is the exact normal
      out.x[v] = prepared.x[v], out.y[v] = prepared.y[v], out.z[v] = prepared.z[v];
      out.nx[v] = prepared.nx[v], out.ny[v] = prepared.ny[v], out.nz[v] = prepared.nz[v];
      for (int k = 0; k < coarse_k; ++k) {
        const glm::vec2 ab = slot_gradient(prepared, k, v);
        out.joint[k * n + v] = prepared.joint[k * n + v];
        out.weight[k * n + v] = prepared.weight[k * n + v];
        out.grad_t1[k * n + v] = ab.x, out.grad_t2[k * n + v] = ab.y;
      }
      continue;
    }
    out.smooth[v] = 1;
    out.x[v] = float(g.p.x), out.y[v] = float(g.p.y), out.z[v] = float(g.p.z);
    out.nx[v] = float(g.n.x), out.ny[v] = float(g.n.y), out.nz[v] = float(g.n.z);
    // A capped list keeps weights w / K (K the kept weights' sum) with derivatives
    // (dw - (w / K) dK) / K; the loop subtracts the (w / K) dK part (its capped-list term), so
    // the stored gradients are dw / K, as rest preparation stores them.
    const int kept = std::min<int>(static_cast<int>(g.influences.size()), kMaxInfluences);
    double kept_weight = 0.0;
    for (int k = 0; k < kept; ++k) kept_weight += g.influences[k].w;
    for (int k = 0; k < kept; ++k) {
      const LimitInfluence& i = g.influences[k];
      out.joint[k * n + v] = i.joint;
      out.weight[k * n + v] = static_cast<float>(i.w / kept_weight);
      out.grad_t1[k * n + v] = static_cast<float>(i.a / kept_weight);
      out.grad_t2[k * n + v] = static_cast<float>(i.b / kept_weight);
    }
  }

  ++report.parts;
  report.vertices += n;
  report.crease_edges += topology.crease_pairs.size() / 2;
  for (std::size_t v = 0; v < n; ++v) {
    const uint32_t g = prepared.weld_group[v];
    if (limit[g].defined) {
      report.capped += limit[g].influences.size() > static_cast<std::size_t>(kMaxInfluences);
    } else if (topology.creased[g]) {
      ++report.creased;
    } else if (refiner && non_manifold[g] && !topology.degenerate[g]) {
      ++report.non_manifold;
    } else {
      ++report.degenerate;
    }
  }
  return out;
}

PreparedCharacter prepare_character_with_limit(const Character& character,
                                               const PrepareOptions& options,
                                               RestNormals rest_normals,
                                               const LimitOptions& limit_options) {
  PreparedCharacter prepared = prepare_character(character, options);
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    const PreparedMesh& mesh = prepared.parts[p];
    if (mesh.flat_shaded) {  // no limit surface: every method gives the face normal there
      PreparedMesh none;
      none.flat_shaded = true;
      prepared.limit_parts.push_back(std::move(none));
      continue;
    }
    const Part& part = character.parts[p];
    prepared.limit_parts.push_back(limit_rest_mesh(part.mesh, part.skin < 0, mesh, options,
                                                   limit_options, prepared.limit_report));
  }
  if (rest_normals == RestNormals::kAuthored) return prepared;

  // Again from the limit normals. The limit is a function of positions, weights and creases,
  // none of which the normals change except through the creases, which the first
  // preparation's normals fixed: keep its limit data.
  std::vector<PreparedMesh> limit_parts = std::move(prepared.limit_parts);
  const LimitSurfaceReport limit_report = prepared.limit_report;
  PreparedCharacter again;
  again.character = &character;
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    const PreparedMesh& first = prepared.parts[p];
    if (first.flat_shaded) {
      again.parts.push_back(first);
      continue;
    }
    const PreparedMesh& limit = limit_parts[p];
    RestMesh mesh = character.parts[p].mesh;
    if (character.parts[p].skin < 0) {
      mesh.influences_per_vertex = 0;
      mesh.joints.clear();
      mesh.weights.clear();
    }
    mesh.normals.resize(first.vertex_count);
    for (std::size_t v = 0; v < first.vertex_count; ++v)
      mesh.normals[v] = limit.smooth[v] ? glm::vec3(limit.nx[v], limit.ny[v], limit.nz[v])
                                        : glm::vec3(first.nx[v], first.ny[v], first.nz[v]);
    PreparedMesh prepared_again = prepare_rest_mesh(mesh, options, part_label(character, p));
    prepared_again.smooth = first.smooth;
    prepared_again.report = first.report;
    again.parts.push_back(std::move(prepared_again));
  }
  again.limit_parts = std::move(limit_parts);
  again.limit_report = limit_report;
  again.limit_report.rest_normals_from_limit = true;
  return again;
}

}  // namespace skinray
