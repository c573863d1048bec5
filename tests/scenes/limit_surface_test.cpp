// Issue 14: the limit-surface reference. Its independent oracle is uniform Loop refinement
// (Far::PrimvarRefiner::Interpolate, not the limit masks) of the welded rest mesh with every
// joint's weight carried as a primvar, the refined mesh posed by a literal double-precision
// skin (LBS or DQS), and its face normals at the original vertices: they converge to the limit
// reference. Also: a uniform affine rig (exact, eq2, eq3 equal the reference, blended does
// not), the fine arm (exact within 0.1 degrees of the reference), the issue's table on the
// shared characters, and the vertices the limit cannot serve.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <glm/gtc/matrix_transform.hpp>

#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "scenes/limit_surface.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

const std::filesystem::path kModels = SKINRAY_SHARED_MODELS;

#define SKIP_WITHOUT_MODELS()                  \
  if (!std::filesystem::is_directory(kModels)) \
  GTEST_SKIP() << "shared models folder " << kModels << " is absent; real-file tests skipped"

// A primvar buffer of `dims` doubles per vertex, in PrimvarRefiner's interface.
struct Buffer {
  int dims = 0;
  std::vector<double> data;
};
struct Ref {
  Buffer* buffer;
  int index;
  double* values() const { return buffer->data.data() + std::size_t(index) * buffer->dims; }
  void Clear() { std::fill(values(), values() + buffer->dims, 0.0); }
  void AddWithWeight(const Ref& src, double weight) {
    double* out = values();
    const double* in = src.values();
    for (int d = 0; d < buffer->dims; ++d) out[d] += weight * in[d];
  }
};
struct View {
  Buffer* buffer;
  Ref operator[](int i) const { return {buffer, i}; }
};

// One part's welded rest mesh refined `levels` times: per refined vertex its position and the
// weight of every palette bone; the refined triangles. Vertex i < welded count descends from
// welded vertex i (OpenSubdiv orders a level's vertices from vertices first by default).
struct Refined {
  int bones = 0;
  std::vector<glm::dvec3> position;
  std::vector<std::vector<double>> weight;  // [vertex][bone]
  std::vector<glm::ivec3> triangles;
};

Refined refine_uniformly(const Part& part, const PreparedMesh& mesh, int levels) {
  const int groups = static_cast<int>(mesh.weld_group_count);
  int bones = 1;
  const int k = part.skin < 0 ? 0 : part.mesh.influences_per_vertex;
  for (uint16_t j : part.mesh.joints) bones = std::max(bones, j + 1);
  if (k == 0) bones = 1;
  Buffer base{3 + bones, std::vector<double>(std::size_t(groups) * (3 + bones), 0.0)};
  std::vector<int> faces;
  for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
    double* row = base.data.data() + std::size_t(mesh.weld_group[v]) * base.dims;
    row[0] = mesh.x[v], row[1] = mesh.y[v], row[2] = mesh.z[v];
    std::fill(row + 3, row + base.dims, 0.0);
    if (k == 0) {
      row[3] = 1.0;
      continue;
    }
    double sum = 0.0;
    for (int i = 0; i < k; ++i) sum += part.mesh.weights[v * k + i];
    for (int i = 0; i < k; ++i)
      row[3 + part.mesh.joints[v * k + i]] += part.mesh.weights[v * k + i] / sum;
  }
  for (const glm::uvec3& t : mesh.triangles) {
    const uint32_t a = mesh.weld_group[t[0]], b = mesh.weld_group[t[1]], c = mesh.weld_group[t[2]];
    if (a == b || b == c || a == c) continue;
    faces.insert(faces.end(), {int(a), int(b), int(c)});
  }
  const std::vector<int> three(faces.size() / 3, 3);
  Far::TopologyDescriptor descriptor;
  descriptor.numVertices = groups;
  descriptor.numFaces = static_cast<int>(three.size());
  descriptor.numVertsPerFace = three.data();
  descriptor.vertIndicesPerFace = faces.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(
      Factory::Create(descriptor, Factory::Options(Sdc::SCHEME_LOOP, sdc)));
  refiner->RefineUniform(Far::TopologyRefiner::UniformOptions(levels));

  Buffer level_data = base;
  Far::PrimvarRefinerReal<double> primvars(*refiner);
  for (int level = 1; level <= levels; ++level) {
    Buffer next{base.dims, std::vector<double>(
                               std::size_t(refiner->GetLevel(level).GetNumVertices()) * base.dims)};
    View destination{&next};
    primvars.Interpolate(level, View{&level_data}, destination);
    level_data = std::move(next);
  }
  Refined out;
  out.bones = bones;
  const Far::TopologyLevel& last = refiner->GetLevel(levels);
  const int n = last.GetNumVertices();
  out.position.resize(n);
  out.weight.resize(n);
  for (int v = 0; v < n; ++v) {
    const double* row = level_data.data.data() + std::size_t(v) * base.dims;
    out.position[v] = {row[0], row[1], row[2]};
    out.weight[v].assign(row + 3, row + base.dims);
  }
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const auto fv = last.GetFaceVertices(f);
    out.triangles.push_back({fv[0], fv[1], fv[2]});
  }
  return out;
}

// Quaternions (x, y, z, w) for the literal DQS.
glm::dvec4 qmul(glm::dvec4 a, glm::dvec4 b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
glm::dvec4 qconj(glm::dvec4 a) {
  return {-a.x, -a.y, -a.z, a.w};
}

// The refined vertex posed by the part's bones, literally: LBS sum_i w_i M_i P, or DQS
// (Kavan et al. 2008 with the scale/shear applied first, as skinning/README.md states).
glm::dvec3 pose_vertex(const FramePose& pose, std::size_t part, const std::vector<double>& w,
                       glm::dvec3 p) {
  const std::vector<BoneMatrix>& bones = pose.part_bones[part];
  if (pose.skinning == SkinningModel::kLinearBlend) {
    glm::dvec3 out(0.0);
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w[i] == 0.0) continue;
      for (int r = 0; r < 3; ++r)
        out[r] += w[i] * glm::dot(glm::dvec4(bones[i].row[r]), glm::dvec4(p, 1.0));
    }
    return out;
  }
  const std::vector<BoneDualQuaternion>& dqs = pose.part_bone_dqs[part];
  const std::size_t pivot = std::max_element(w.begin(), w.end()) - w.begin();
  glm::dmat3 s(0.0);
  glm::dvec4 r(0.0), e(0.0);
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w[i] == 0.0) continue;
    const double sign = glm::dot(glm::dvec4(dqs[i].real), glm::dvec4(dqs[pivot].real)) < 0 ? -1 : 1;
    s += w[i] * glm::dmat3(dqs[i].scale_shear);
    r += sign * w[i] * glm::dvec4(dqs[i].real);
    e += sign * w[i] * glm::dvec4(dqs[i].dual);
  }
  const double norm2 = glm::dot(r, r);
  const glm::dvec3 u = s * p;
  const glm::dvec4 rotated = qmul(qmul(r, glm::dvec4(u, 0.0)), qconj(r));
  const glm::dvec4 translation = 2.0 * qmul(e, qconj(r));
  return (glm::dvec3(rotated) + glm::dvec3(translation)) / norm2;
}

// Area-weighted face normals at the original (welded) vertices of the refined mesh, posed
// (`pose`) or at rest (nullptr).
std::vector<glm::dvec3> refined_normals(const Refined& refined, std::size_t groups,
                                        const FramePose* pose, std::size_t part) {
  std::vector<glm::dvec3> posed(refined.position.size());
  for (std::size_t v = 0; v < posed.size(); ++v)
    posed[v] = pose ? pose_vertex(*pose, part, refined.weight[v], refined.position[v])
                    : refined.position[v];
  std::vector<glm::dvec3> sum(groups, glm::dvec3(0.0));
  for (const glm::ivec3& t : refined.triangles) {
    const glm::dvec3 cross = glm::cross(posed[t[1]] - posed[t[0]], posed[t[2]] - posed[t[0]]);
    for (int c = 0; c < 3; ++c)
      if (std::size_t(t[c]) < groups) sum[t[c]] += cross;
  }
  for (glm::dvec3& n : sum) n = glm::normalize(n);
  return sum;
}

struct CharacterAtTime {
  Character character;
  int animation = 0;
  double time = 0.0;
  PrepareOptions prepare;
};

// The mean angle (degrees) between the limit reference and the refined oracle at each level.
std::vector<double> oracle_errors(const CharacterAtTime& c, std::vector<int> levels,
                                  SkinningModel skinning, const LimitOptions& limit = {}) {
  const PreparedCharacter prepared =
      prepare_character_with_limit(c.character, c.prepare, RestNormals::kLimit, limit);
  const FramePose pose = sample_frame_pose(c.character, c.animation, c.time, skinning);
  const NormalMethod methods[] = {NormalMethod::kExact, NormalMethod::kLimit};
  const PosedCharacter posed = pose_character(prepared, pose, methods);
  std::vector<double> errors;
  for (int level : levels) {
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
      const PreparedMesh& mesh = prepared.parts[p];
      if (mesh.flat_shaded) continue;
      const Refined refined = refine_uniformly(c.character.parts[p], mesh, level);
      const std::vector<glm::dvec3> oracle =
          refined_normals(refined, mesh.weld_group_count, &pose, p);
      const Vec3Soa& reference = posed.parts[p].normals[method_index(NormalMethod::kLimit)];
      for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
        if (!prepared.limit_parts[p].smooth[v]) continue;
        sum += angle_degrees(oracle[mesh.weld_group[v]], glm::dvec3(reference[v]));
        ++count;
      }
    }
    errors.push_back(sum / double(count));
    std::printf(
        "level %d: mean angle of the refined mesh's normals to the limit reference %.5f deg\n",
        level, errors.back());
  }
  return errors;
}

// Each level at least 1.5x closer, and the last within `last_below` degrees: a constant offset
// between the reference and the surface would stop the fall.
void expect_converges(const std::vector<double>& errors, double last_below) {
  for (std::size_t i = 1; i < errors.size(); ++i)
    EXPECT_GE(errors[i - 1] / errors[i], 1.5) << "level " << i + 1;
  EXPECT_LT(errors.back(), last_below);
}

CharacterAtTime builtin_arm(int resolution) {
  CharacterAtTime c;
  c.character = make_builtin_character("arm", resolution);
  c.time = c.character.showcase_time.value();
  return c;
}

CharacterAtTime shared(const char* file, double time, int animation = 0,
                       bool smooth_missing_normals = false) {
  CharacterAtTime c;
  c.character = load_gltf(kModels / file);
  c.animation = animation;
  c.time = time;
  c.prepare.smooth_missing_normals = smooth_missing_normals;
  return c;
}

TEST(LimitSurface, RefinementConvergesToTheLimitOnTheArm) {
  expect_converges(oracle_errors(builtin_arm(16), {1, 2, 3, 4}, SkinningModel::kLinearBlend),
                   0.005);
}

TEST(LimitSurface, RefinementConvergesToTheLimitUnderDualQuaternions) {
  expect_converges(oracle_errors(builtin_arm(16), {1, 2, 3, 4}, SkinningModel::kDualQuaternion),
                   0.005);
}

TEST(LimitSurface, RefinementConvergesToTheLimitOnASharedCharacter) {
  SKIP_WITHOUT_MODELS();
  // RiggedFigure's split normals are its faceting, not creases: one smooth surface.
  LimitOptions smooth;
  smooth.hard_edge_creases = false;
  expect_converges(oracle_errors(shared("RiggedFigure.glb", 0.6), {1, 2, 3, 4},
                                 SkinningModel::kLinearBlend, smooth),
                   0.25);
}

// Every bone the same affine matrix (rotation, non-uniform scale, translation): the posed
// surface is that matrix applied to the rest surface, so with the limit's rest normals the
// methods that transform normals by the inverse-transpose equal the reference, and `blended`
// (the matrix itself) does not.
TEST(LimitSurface, UniformAffineRigMatchesTheReferenceExceptBlended) {
  const Character character = make_builtin_character("arm", 16);
  const PreparedCharacter prepared =
      prepare_character_with_limit(character, PrepareOptions{}, RestNormals::kLimit);
  FramePose pose = sample_frame_pose(character, -1, 0.0);
  const glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(0.3, -0.2, 0.5)) *
                       glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1, 2, 3))) *
                       glm::scale(glm::dmat4(1.0), glm::dvec3(2.0, 0.5, 1.3));
  for (std::size_t p = 0; p < pose.part_bones.size(); ++p) {
    for (BoneMatrix& bone : pose.part_bones[p])
      for (int r = 0; r < 3; ++r)
        bone.row[r] = glm::vec4(float(m[0][r]), float(m[1][r]), float(m[2][r]), float(m[3][r]));
    compute_bone_normals(pose.part_bones[p], pose.part_bone_normals[p]);
  }
  std::vector<NormalMethod> methods(kLinearBlendMethods.begin(), kLinearBlendMethods.end());
  methods.push_back(NormalMethod::kLimit);
  const PosedCharacter posed = pose_character(prepared, pose, methods);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, methods);
  ASSERT_TRUE(stats.has_limit);
  ASSERT_GT(stats.vs_limit[method_index(NormalMethod::kExact)].count, 600u);  // every vertex
  for (NormalMethod method : {NormalMethod::kExact, NormalMethod::kEq2, NormalMethod::kEq3})
    EXPECT_LT(stats.vs_limit[method_index(method)].max_deg, 1e-4) << method_name(method);
  EXPECT_GT(stats.vs_limit[method_index(NormalMethod::kBlended)].mean_deg, 5.0);
}

// The arm at R = 128 is smooth and finely tessellated: its exact normals are the limit's.
TEST(LimitSurface, FineArmExactAgreesWithTheLimit) {
  const Character character = make_builtin_character("arm", 128);
  const PreparedCharacter prepared =
      prepare_character_with_limit(character, PrepareOptions{}, RestNormals::kLimit);
  const NormalMethod methods[] = {NormalMethod::kExact, NormalMethod::kEq2,
                                  NormalMethod::kRecomputed, NormalMethod::kLimit};
  const PosedCharacter posed = pose_at(prepared, 0, character.showcase_time.value(), methods);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, methods);
  const AngleErrorStats& exact = stats.vs_limit[method_index(NormalMethod::kExact)];
  const AngleErrorStats& eq2 = stats.vs_limit[method_index(NormalMethod::kEq2)];
  std::printf("arm R=128 vs limit: exact mean %.4f p95 %.4f, eq2 mean %.4f p95 %.4f deg\n",
              exact.mean_deg, exact.p95_deg, eq2.mean_deg, eq2.p95_deg);
  EXPECT_EQ(stats.limit.excluded(), 0u);
  EXPECT_LT(exact.mean_deg, 0.1);
  EXPECT_GT(eq2.mean_deg, 10 * exact.mean_deg);  // the approximations are not
}

// The issue's table, measured by uniform refinement at the stated level: the refined surface's
// rest normals (face normals at the original vertices) are every method's input normals, and
// its posed face normals the reference. Mean / p95 degrees within 10% of the table; the p95 of
// RiggedSimple's 160 vertices is a step function (one vertex moves it by degrees) and the
// table's percentile rule is not stated, so there only the means are held to it.
struct TableRow {
  const char* file;
  const char* animation;
  double time;
  int level;
  bool smooth_missing_normals;
  // exact, eq2, eq3, blended, recomputed: mean, p95
  double figures[5][2];
};

TEST(LimitSurface, UniformRefinementReproducesTheIssueTable) {
  SKIP_WITHOUT_MODELS();
  const TableRow rows[] = {
      {"CesiumMan.glb",
       "",
       1.0,
       3,
       false,
       {{0.36, 1.5}, {1.61, 7.6}, {1.67, 8.2}, {1.67, 8.2}, {0.88, 3.9}}},
      {"Fox.glb",
       "Run",
       0.4,
       2,
       true,
       {{2.91, 11.1}, {6.03, 29.0}, {6.06, 27.6}, {6.06, 27.6}, {6.52, 20.1}}},
      {"RiggedFigure.glb",
       "",
       0.6,
       2,
       false,
       {{1.17, 4.8}, {1.70, 8.5}, {1.75, 8.5}, {1.75, 8.5}, {6.80, 17.1}}},
      {"RiggedSimple.glb",
       "",
       1.0,
       2,
       false,
       {{3.12, 9.4}, {4.37, 12.1}, {4.46, 12.1}, {4.46, 12.1}, {6.58, 23.4}}},
  };
  for (const TableRow& row : rows) {
    Character character = load_gltf(kModels / row.file);
    int animation = 0;
    for (std::size_t a = 0; a < character.animations.size(); ++a)
      if (character.animations[a].name == row.animation) animation = int(a);
    PrepareOptions options;
    options.smooth_missing_normals = row.smooth_missing_normals;
    // The refined reference of every part, at rest and posed.
    const PreparedCharacter coarse = prepare_character(character, options);
    const FramePose pose = sample_frame_pose(character, animation, row.time);
    std::vector<std::vector<glm::dvec3>> reference(coarse.parts.size());
    for (std::size_t p = 0; p < coarse.parts.size(); ++p) {
      const PreparedMesh& mesh = coarse.parts[p];
      ASSERT_FALSE(mesh.flat_shaded);
      const Refined refined = refine_uniformly(character.parts[p], mesh, row.level);
      const std::vector<glm::dvec3> rest =
          refined_normals(refined, mesh.weld_group_count, nullptr, p);
      reference[p] = refined_normals(refined, mesh.weld_group_count, &pose, p);
      RestMesh& rest_mesh = character.parts[p].mesh;
      rest_mesh.normals.resize(mesh.vertex_count);
      for (std::size_t v = 0; v < mesh.vertex_count; ++v)
        rest_mesh.normals[v] = glm::vec3(rest[mesh.weld_group[v]]);
    }
    const PreparedCharacter prepared = prepare_character(character, options);
    const PosedCharacter posed = pose_character(prepared, pose, kLinearBlendMethods);
    for (int m = 0; m < 5; ++m) {
      const NormalMethod method = kLinearBlendMethods[m];
      std::vector<double> angles;
      for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
        const PreparedMesh& mesh = prepared.parts[p];
        const Vec3Soa& normals = posed.parts[p].normals[method_index(method)];
        for (std::size_t v = 0; v < mesh.vertex_count; ++v)
          angles.push_back(angle_degrees(glm::dvec3(normals[v]), reference[p][mesh.weld_group[v]]));
      }
      const AngleErrorStats s = summarize_angles(angles);
      std::printf("%-17s level %d %-10s mean %.2f (table %.2f) p95 %.2f (table %.2f)\n", row.file,
                  row.level, std::string(method_name(method)).c_str(), s.mean_deg,
                  row.figures[m][0], s.p95_deg, row.figures[m][1]);
      EXPECT_NEAR(s.mean_deg, row.figures[m][0], 0.1 * row.figures[m][0])
          << row.file << " " << method_name(method) << " mean";
      if (angles.size() > 200) {
        EXPECT_NEAR(s.p95_deg, row.figures[m][1], 0.1 * row.figures[m][1])
            << row.file << " " << method_name(method) << " p95";
      }
    }
  }
}

// A rigid one-part character (one node at the origin) with the given triangles; `normals`
// empty: computed.
Character rigid_character(std::vector<glm::vec3> positions, std::vector<glm::uvec3> triangles,
                          std::vector<glm::vec3> normals = {}) {
  Character c;
  c.name = "test";
  c.source = "test.gltf";
  c.nodes.push_back(Node{"root", -1, {}});
  Part part;
  part.name = "shape";
  part.node = 0;
  part.mesh.positions = std::move(positions);
  part.mesh.triangles = std::move(triangles);
  part.mesh.normals = std::move(normals);
  c.parts.push_back(std::move(part));
  return c;
}

// A regular octahedron with one vertex per face corner and flat normals (24 vertices welded
// to 6): every edge is a hard edge.
Character faceted_octahedron() {
  const glm::vec3 axis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::uvec3> triangles;
  for (int sx : {0, 1})
    for (int sy : {2, 3})
      for (int sz : {4, 5}) {
        glm::vec3 a = axis[sx], b = axis[sy], c = axis[sz];
        if (glm::dot(glm::cross(b - a, c - a), a + b + c) < 0) std::swap(b, c);  // outward
        const uint32_t first = uint32_t(positions.size());
        for (glm::vec3 corner : {a, b, c}) {
          positions.push_back(corner);
          normals.push_back(glm::normalize(a + b + c));
        }
        triangles.push_back({first, first + 1, first + 2});
      }
  return rigid_character(positions, triangles, normals);
}

TEST(LimitSurface, HardEdgesAreCreasesAndTheirVerticesAreLeftOut) {
  const Character octahedron = faceted_octahedron();
  const PreparedCharacter creased =
      prepare_character_with_limit(octahedron, PrepareOptions{}, RestNormals::kAuthored);
  EXPECT_EQ(creased.limit_report.crease_edges, 12u);
  EXPECT_EQ(creased.limit_report.creased, 24u);
  EXPECT_EQ(creased.limit_report.excluded(), 24u);

  // Smooth over the edges, the limit at each vertex is, by symmetry, normal to the axis.
  LimitOptions smooth;
  smooth.hard_edge_creases = false;
  const PreparedCharacter prepared =
      prepare_character_with_limit(octahedron, PrepareOptions{}, RestNormals::kAuthored, smooth);
  EXPECT_EQ(prepared.limit_report.excluded(), 0u);
  const PreparedMesh& limit = prepared.limit_parts[0];
  for (std::size_t v = 0; v < limit.vertex_count; ++v) {
    const glm::dvec3 corner = glm::dvec3(octahedron.parts[0].mesh.positions[v]);
    EXPECT_LT(angle_degrees(glm::dvec3(limit.nx[v], limit.ny[v], limit.nz[v]), corner), 1e-4);
    // The limit point lies inside the octahedron, on the axis.
    const glm::dvec3 p(limit.x[v], limit.y[v], limit.z[v]);
    EXPECT_LT(glm::length(glm::cross(p, corner)), 1e-6);
    EXPECT_LT(glm::length(p), 1.0);
  }
}

// A non-manifold edge (three triangles on it) and a zero-area triangle: their vertices are
// counted and left out, and the rest of the surface still has a reference.
TEST(LimitSurface, NonManifoldAndDegenerateVerticesAreCountedAndLeftOut) {
  std::vector<glm::vec3> positions = {{0, 0, 0},
                                      {0, 0, 1},
                                      {1, 0, 0.5},
                                      {-1, 0, 0.5},
                                      {0, 1, 0.5},
                                      // a separate fan with a zero-area triangle
                                      {3, 0, 0},
                                      {4, 0, 0},
                                      {4, 1, 0},
                                      {3, 1, 0},
                                      {5, 0, 0}};
  std::vector<glm::uvec3> triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4},   // three on edge 0-1
                                       {5, 6, 7}, {5, 7, 8}, {6, 5, 9}};  // 5, 6, 9 collinear
  const Character character = rigid_character(positions, triangles);
  const PreparedCharacter prepared =
      prepare_character_with_limit(character, PrepareOptions{}, RestNormals::kLimit);
  const LimitSurfaceReport& report = prepared.limit_report;
  EXPECT_EQ(report.non_manifold, 2u);  // the edge's two ends
  EXPECT_EQ(report.degenerate, 3u);    // the zero-area triangle's corners
  EXPECT_LT(report.excluded(), positions.size());
  const NormalMethod methods[] = {NormalMethod::kExact, NormalMethod::kRecomputed,
                                  NormalMethod::kLimit};
  const PosedCharacter posed = pose_at(prepared, -1, 0.0, methods);
  const CharacterErrorStats stats = character_error_stats(prepared, posed, methods);
  EXPECT_EQ(stats.vs_limit[method_index(NormalMethod::kExact)].count,
            positions.size() - report.excluded());
  const Vec3Soa& reference = posed.parts[0].normals[method_index(NormalMethod::kLimit)];
  for (std::size_t v = 0; v < positions.size(); ++v)
    EXPECT_TRUE(std::isfinite(reference.x[v]) && std::isfinite(reference.y[v]) &&
                std::isfinite(reference.z[v]));
}

// A skinned fan: a centre vertex (joint 0) and a ring of ten (joint i each), plus an isolated
// vertex. The centre's limit reads eleven joints: its list is capped at kMaxInfluences.
Character skinned_fan() {
  constexpr int kRing = 10;
  Character c;
  c.name = "fan";
  c.source = "fan.gltf";
  Skin skin;
  for (int j = 0; j <= kRing; ++j) {
    c.nodes.push_back(Node{"joint" + std::to_string(j), -1, {}});
    skin.joints.push_back(j);
    skin.inverse_bind.push_back(glm::dmat4(1.0));
  }
  c.skins.push_back(skin);
  Part part;
  part.node = 0;
  part.skin = 0;
  RestMesh& mesh = part.mesh;
  mesh.influences_per_vertex = 1;
  mesh.positions.push_back({0, 0, 0.3f});
  mesh.joints.push_back(0);
  for (int i = 0; i < kRing; ++i) {
    const double a = 2 * M_PI * i / kRing;
    mesh.positions.push_back({float(std::cos(a)), float(std::sin(a)), 0.0f});
    mesh.joints.push_back(uint16_t(i + 1));
    mesh.triangles.push_back({0u, uint32_t(i + 1), uint32_t((i + 1) % kRing + 1)});
  }
  mesh.positions.push_back({5, 5, 5});  // isolated
  mesh.joints.push_back(0);
  mesh.weights.assign(mesh.positions.size(), 1.0f);
  c.parts.push_back(part);
  return c;
}

TEST(LimitSurface, LongLimitListsAreCappedAndIsolatedVerticesLeftOut) {
  const Character fan = skinned_fan();
  const PreparedCharacter prepared =
      prepare_character_with_limit(fan, PrepareOptions{}, RestNormals::kLimit);
  const LimitSurfaceReport& report = prepared.limit_report;
  EXPECT_EQ(report.capped, 1u);
  EXPECT_EQ(report.degenerate, 1u);  // the isolated vertex
  EXPECT_EQ(report.excluded(), 1u);
  const PreparedMesh& limit = prepared.limit_parts[0];
  ASSERT_EQ(limit.influence_count, kMaxInfluences);
  double sum = 0.0;
  for (int k = 0; k < limit.influence_count; ++k) sum += limit.weight[k * limit.vertex_count];
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // The centre keeps its own joint first (the largest weight: DQS's sign pivot).
  EXPECT_EQ(limit.joint[0], 0);
  // By symmetry the centre's limit normal is +z, and the bent pose moves it, finitely.
  EXPECT_LT(angle_degrees(glm::dvec3(limit.nx[0], limit.ny[0], limit.nz[0]), {0, 0, 1}), 1e-4);
  FramePose pose = sample_frame_pose(fan, -1, 0.0);
  const uint16_t kept = limit.joint[1 * limit.vertex_count];  // a ring joint the cap kept
  pose.part_bones[0][kept].row[2].w = 0.5f;                   // lifts its vertex
  compute_bone_normals(pose.part_bones[0], pose.part_bone_normals[0]);
  const NormalMethod methods[] = {NormalMethod::kExact, NormalMethod::kLimit};
  const PosedCharacter posed = pose_character(prepared, pose, methods);
  const Vec3Soa& reference = posed.parts[0].normals[method_index(NormalMethod::kLimit)];
  EXPECT_GT(angle_degrees(glm::dvec3(reference[0]), {0, 0, 1}), 0.1);
  EXPECT_TRUE(std::isfinite(reference.x[0]) && std::isfinite(reference.z[0]));
}

// A part whose faces all collapse when welded: no limit surface, nothing on standard output
// (OpenSubdiv would print an error there), every vertex left out as degenerate.
TEST(LimitSurface, APartWithNoFacesHasNoLimitAndPrintsNothing) {
  const Character collapsed = rigid_character({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}, {{0, 1, 2}});
  testing::internal::CaptureStdout();
  const PreparedCharacter prepared =
      prepare_character_with_limit(collapsed, PrepareOptions{}, RestNormals::kLimit);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(prepared.limit_report.degenerate, 3u);
  EXPECT_EQ(prepared.limit_report.excluded(), 3u);
}

// A vertex on more faces than OpenSubdiv takes (65535): the part gets no limit surface, every
// vertex is left out as degenerate, nothing is printed on standard output, and the time stays
// that of the data.
TEST(LimitSurface, AVertexOfHugeValenceIsRefusedQuietly) {
  constexpr uint32_t kFaces = 70000;
  std::vector<glm::vec3> positions = {{0, 0, 1}};
  std::vector<glm::uvec3> triangles;
  for (uint32_t i = 0; i < kFaces; ++i) {
    const double a = 2 * M_PI * i / kFaces;
    positions.push_back({float(std::cos(a)), float(std::sin(a)), 0.0f});
    triangles.push_back({0u, i + 1, (i + 1) % kFaces + 1});
  }
  const Character fan = rigid_character(positions, triangles);
  testing::internal::CaptureStdout();
  const PreparedCharacter prepared =
      prepare_character_with_limit(fan, PrepareOptions{}, RestNormals::kLimit);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(prepared.limit_report.degenerate, positions.size());
  EXPECT_EQ(prepared.limit_report.excluded(), positions.size());
}

}  // namespace
}  // namespace skinray
