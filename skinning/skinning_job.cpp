#include "skinning/skinning_job.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "skinning/kernel/skinning_kernel.h"
#include "skinning/kernel/tangent_projection.h"
#include "skinning/normal_map.h"

namespace skinray {
namespace {

using kernel::KernelArgs;

// The largest of `count` joint indices. A value (not std::max's reference) accumulator so that
// the reduction stays in registers and vectorizes (vpmaxuw); Run() checks every index on each
// call, so this pass is part of the per-frame cost. GCC compiles it for AVX-512, AVX2 and
// baseline x86-64 and picks one at load time.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
uint16_t
max_joint_index(const uint16_t* __restrict joint, std::size_t count) {
  uint16_t largest = 0;
  for (std::size_t i = 0; i < count; ++i) largest = joint[i] > largest ? joint[i] : largest;
  return largest;
}

// From this many vertices on, the AVX-512 path writes its outputs with streaming stores: the
// 24 bytes per vertex then no longer fit the core's L2 cache, and a plain store would first
// read each line from memory (an extra 24 bytes of traffic per vertex in a loop that is close
// to memory-bound at this size).
constexpr std::size_t kStreamVertices = std::size_t{1} << 18;

// Calls f.template operator()<K, Model>() with the kernel model of `skinning` for `method`
// (LinearBlend or DualQuaternionBlend; exact with its last gradient implied when the rest data
// is so laid out) and a run-time influence count; R{} for kRecomputed and for a method the
// model does not have. Resolves the loop's template parameters for the per-vertex code here.
template <class R, class F>
R with_model(const KernelArgs& args, SkinningModel skinning, int k_count, NormalMethod method,
             F&& f) {
  return kernel::with_kernel_params(k_count, method, [&]<int K, NormalMethod M>() -> R {
    const auto of_model = [&]<template <NormalMethod, bool> class Model>() -> R {
      if constexpr (M == NormalMethod::kRecomputed ||
                    !skinning_has_method(Model<M, false>::kSkinning, M)) {
        return R{};
      } else if constexpr (M == NormalMethod::kExact) {
        if (args.implied_last_gradient) return f.template operator()<K, Model<M, true>>();
        return f.template operator()<K, Model<M, false>>();
      } else {
        return f.template operator()<K, Model<M, false>>();
      }
    };
    if (skinning == SkinningModel::kDualQuaternion)
      return of_model.template operator()<kernel::DualQuaternionBlend>();
    return of_model.template operator()<kernel::LinearBlend>();
  });
}

// Double-precision normal of one vertex by `method` of `skinning` (no fallback), for the rare
// vertices whose fast result was degenerate: the kernels' formulas with double lanes.
kernel::NormalSample<double> vertex_normal(const KernelArgs& args, SkinningModel skinning,
                                           int k_count, std::size_t v, NormalMethod method) {
  const kernel::ScalarIo<double> io{args};
  return with_model<kernel::NormalSample<double>>(
      args, skinning, k_count, method, [&]<int K, class Model>() {
        const kernel::Vec3<double> rest{io.load(args.x, v), io.load(args.y, v), io.load(args.z, v)};
        const kernel::Vec3<double> rest_n{io.load(args.nx, v), io.load(args.ny, v),
                                          io.load(args.nz, v)};
        const auto sums = kernel::influence_sums<K, Model>(io, v, rest);
        return Model::normal(sums, rest, Model::position(sums, rest), rest_n);
      });
}

// The method's fallback chain (normal_methods.h) for vertices the kernel left at (0, 0, 0).
void fix_zero_normals(const KernelArgs& args, SkinningModel skinning, int k_count,
                      NormalMethod method, std::size_t begin, std::size_t end) {
  for (std::size_t v = begin; v < end; ++v) {
    if (args.onx[v] != 0.0f || args.ony[v] != 0.0f || args.onz[v] != 0.0f) continue;
    glm::dvec3 n(args.nx[v], args.ny[v], args.nz[v]);  // last resort: the rest normal
    for (NormalMethod fallback : method_fallbacks(method, skinning)) {
      const kernel::NormalSample<double> c = vertex_normal(args, skinning, k_count, v, fallback);
      const double len2 = c.n0 * c.n0 + c.n1 * c.n1 + c.n2 * c.n2;
      if (kernel::normal_is_defined(len2, c.scale2) && std::isfinite(len2)) {
        n = glm::dvec3(c.n0, c.n1, c.n2);
        break;
      }
    }
    n = glm::normalize(n);
    args.onx[v] = static_cast<float>(n.x);
    args.ony[v] = static_cast<float>(n.y);
    args.onz[v] = static_cast<float>(n.z);
  }
}

struct TangentArgs {
  const float *c, *d;  // rest tangent t = c t1 + d t2
  float *x, *y, *z;    // posed unit tangents
  float* cofactor[9];  // exact: cof(J) t, cof(J) s, cof(J) n' (xyz each); null: not asked
};

// The skinning map's derivative without its weight terms, applied to `n`, with the factor the
// model's tangent() carries (DQS: |r|^2): linear blend A n, dual quaternions the blended rotation
// of S n. It is J n' (the weight gradients lie in the tangent plane, g_i . n' = 0), and the
// morph's share A dt of J t.
template <class Model, class Sums>
kernel::Vec3<float> blended_linear_map(const Sums& sums, const kernel::Vec3<float>& n) {
  if constexpr (Model::kSkinning == SkinningModel::kLinearBlend) {
    return kernel::times(sums.a, n);
  } else {
    float m[3][3], rotation[3][3];
    kernel::expand_symmetric(sums.s, m);
    kernel::scaled_rotation(sums.r, rotation);
    return kernel::times(rotation, kernel::times(m, n));
  }
}

glm::vec3 to_glm(const kernel::Vec3<float>& v) {
  return {v.x, v.y, v.z};
}

// Vertex v's outputs from the method's posed tangent J t (orthonormalized against the posed
// normal the job wrote): its unit tangent, and for exact with the cofactor asked for, the
// normal-map cofactor from J t, J s (s = n' x t) and J n'. Returns false where the tangent had
// no part off the normal (it is then tangent_frame(N)'s t1).
bool write_tangent_outputs(const KernelArgs& args, const TangentArgs& out, std::size_t v,
                           const glm::vec3& jt, const glm::vec3& js, const glm::vec3& jn) {
  const glm::vec3 normal(args.onx[v], args.ony[v], args.onz[v]);
  glm::vec3 tangent;
  const bool projected = project_tangent(jt, normal, &tangent);
  out.x[v] = tangent.x, out.y[v] = tangent.y, out.z[v] = tangent.z;
  if (!out.cofactor[0]) return projected;
  CofactorColumns cof = cofactor_columns(jt, js, jn);
  // Scaled so that cof(J) n' is the unit exact normal: interpolated like the normals, a flat
  // texel then shades as exact's unmapped normal does. Where that normal is not defined (the
  // normal test of the loop), the frame of the normal the job wrote.
  const float n2 = glm::dot(cof.n, cof.n);
  if (kernel::normal_is_defined(n2, glm::dot(jt, jt) * glm::dot(js, js)) && std::isfinite(n2)) {
    const float scale = 1.0f / std::sqrt(n2);
    cof = {scale * cof.t, scale * cof.s, scale * cof.n};
  } else {
    cof = {tangent, glm::cross(normal, tangent), normal};
  }
  const glm::vec3 columns[3] = {cof.t, cof.s, cof.n};
  for (int c = 0; c < 9; ++c) out.cofactor[c][v] = columns[c / 3][c % 3];
  return projected;
}

// The posed tangents of vertices [begin, end) by `method`, after the loop wrote their positions
// and unit normals: the model's tangent formula on the same influence sums (one vertex at a
// time, as the loop's formulas over float lanes), orthonormalized against the posed normal.
// Returns how many had no part off the normal (given tangent_frame(N)'s t1).
std::size_t posed_tangents(const KernelArgs& args, const TangentArgs& out, SkinningModel skinning,
                           int k_count, NormalMethod method, std::size_t begin, std::size_t end) {
  const kernel::ScalarIo<float> io{args};
  return with_model<std::size_t>(args, skinning, k_count, method, [&]<int K, class Model>() {
    std::size_t fallbacks = 0;
    for (std::size_t v = begin; v < end; ++v) {
      const kernel::Vec3<float> rest{args.x[v], args.y[v], args.z[v]};
      const kernel::Vec3<float> rest_n{args.nx[v], args.ny[v], args.nz[v]};
      const auto sums = kernel::influence_sums<K, Model>(io, v, rest);
      // The posed position (only exact's tangent reads it; exact jobs always write it).
      const kernel::Vec3<float> p = args.ox
                                        ? kernel::Vec3<float>{args.ox[v], args.oy[v], args.oz[v]}
                                        : Model::position(sums, rest);
      const kernel::Vec3<float> t = Model::tangent(sums, rest, p, rest_n, out.c[v], out.d[v]);
      glm::vec3 js(0.0f), jn(0.0f);
      if constexpr (Model::kMethod == NormalMethod::kExact) {
        if (out.cofactor[0]) {
          // s = n' x t = c t2 - d t1 (t1 x t2 = n').
          js = to_glm(Model::tangent(sums, rest, p, rest_n, -out.d[v], out.c[v]));
          jn = to_glm(blended_linear_map<Model>(sums, rest_n));
        }
      }
      if (!write_tangent_outputs(args, out, v, to_glm(t), js, jn)) ++fallbacks;
    }
    return fallbacks;
  });
}

struct MorphArgs {
  std::span<const uint32_t> vertices;
  std::span<const glm::vec3> dt1, dt2;
};

// The exact method on a morphed rest surface (skinning/README.md, "Morph targets"), at the
// morph vertices in [begin, end) after the loop, which read the morphed positions: J t1 and J t2
// of the loop's formulas plus A dt1 and A dt2 (blended_linear_map: the map's part without weight
// terms), their normal (zero where it is not defined, for the fallback chain after), or with
// `tangents`, from the same J the tangent and cofactor (after the normals are final). Returns
// how many normals were not defined, or how many tangents had no part off the normal.
std::size_t morph_exact_pass(const KernelArgs& args, const TangentArgs* tangents,
                             SkinningModel skinning, int k_count, const MorphArgs& morph,
                             std::size_t begin, std::size_t end) {
  const kernel::ScalarIo<float> io{args};
  const auto first = std::lower_bound(morph.vertices.begin(), morph.vertices.end(), begin);
  return with_model<std::size_t>(
      args, skinning, k_count, NormalMethod::kExact, [&]<int K, class Model>() {
        std::size_t fallbacks = 0;
        for (auto it = first; it != morph.vertices.end() && *it < end; ++it) {
          const std::size_t i = static_cast<std::size_t>(it - morph.vertices.begin()), v = *it;
          const kernel::Vec3<float> rest{args.x[v], args.y[v], args.z[v]};
          const kernel::Vec3<float> rest_n{args.nx[v], args.ny[v], args.nz[v]};
          const auto sums = kernel::influence_sums<K, Model>(io, v, rest);
          const kernel::Vec3<float> p =
              args.ox ? kernel::Vec3<float>{args.ox[v], args.oy[v], args.oz[v]}
                      : Model::position(sums, rest);
          const auto frame_image = [&](float c, float d, const glm::vec3& dt) {
            return to_glm(Model::tangent(sums, rest, p, rest_n, c, d)) +
                   to_glm(blended_linear_map<Model>(sums, {dt.x, dt.y, dt.z}));
          };
          const glm::vec3 j1 = frame_image(1.0f, 0.0f, morph.dt1[i]);
          const glm::vec3 j2 = frame_image(0.0f, 1.0f, morph.dt2[i]);
          if (tangents) {
            const float c = tangents->c[v], d = tangents->d[v];
            const glm::vec3 jn = to_glm(blended_linear_map<Model>(sums, rest_n));
            if (!write_tangent_outputs(args, *tangents, v, c * j1 + d * j2, -d * j1 + c * j2, jn))
              ++fallbacks;
            continue;
          }
          glm::vec3 n = glm::cross(j1, j2);
          const float n2 = glm::dot(n, n);
          if (kernel::normal_is_defined(n2, glm::dot(j1, j1) * glm::dot(j2, j2)) &&
              std::isfinite(n2)) {
            n /= std::sqrt(n2);
          } else {
            n = glm::vec3(0.0f);
            ++fallbacks;
          }
          args.onx[v] = n.x, args.ony[v] = n.y, args.onz[v] = n.z;
        }
        return fallbacks;
      });
}

// The loop reads one triangle of S: the other must agree (to float rounding of a symmetric
// double matrix).
bool symmetric(const glm::mat3& s) {
  float norm = 0.0f;
  for (int c = 0; c < 3; ++c)
    norm = std::max(norm, std::abs(s[c][0]) + std::abs(s[c][1]) + std::abs(s[c][2]));
  for (int c = 0; c < 3; ++c)
    for (int r = c + 1; r < 3; ++r)
      if (!(std::abs(s[c][r] - s[r][c]) <= 1e-6f * norm)) return false;
  return true;
}

bool finite_matrix(const float* m, int count) {
  for (int i = 0; i < count; ++i)
    if (!std::isfinite(m[i])) return false;
  return true;
}

}  // namespace

void SkinningJob::SetRest(const PreparedMesh& mesh) {
  vertex_count = mesh.vertex_count;
  influence_count = mesh.influence_count;
  rest_x = mesh.x, rest_y = mesh.y, rest_z = mesh.z;
  rest_nx = mesh.nx, rest_ny = mesh.ny, rest_nz = mesh.nz;
  joint = mesh.joint;
  weight = mesh.weight;
  grad_t1 = mesh.grad_t1;
  grad_t2 = mesh.grad_t2;
  implied_last_gradient = mesh.implied_last_gradient;
  rest_tc = mesh.tangent_c;
  rest_td = mesh.tangent_s;
}

// Everything Validate() checks, with the joint indices only of vertices [begin, end), so that
// threads running ranges of one job do not each scan the whole mesh.
// The nine normal-map cofactor outputs, in TangentArgs::cofactor's order.
static std::array<std::span<float>, 9> cofactor_outputs(const SkinningJob& job) {
  return {job.out_cof_tx, job.out_cof_ty, job.out_cof_tz, job.out_cof_sx, job.out_cof_sy,
          job.out_cof_sz, job.out_cof_nx, job.out_cof_ny, job.out_cof_nz};
}

// The tangent outputs and inputs of a job that asks for tangents (Validate() made the cofactor
// outputs all vertex_count long or all empty).
static TangentArgs tangent_args(const SkinningJob& job) {
  TangentArgs tangents{job.rest_tc.data(), job.rest_td.data(), job.out_tx.data(),
                       job.out_ty.data(),  job.out_tz.data(),  {}};
  const std::array<std::span<float>, 9> cofactor = cofactor_outputs(job);
  for (int c = 0; c < 9; ++c)
    tangents.cofactor[c] = cofactor[c].empty() ? nullptr : cofactor[c].data();
  return tangents;
}

static bool validate_job(const SkinningJob& job, std::size_t begin, std::size_t end,
                         std::string* why) {
  const auto& [skinning, method, kernel, bones, bone_normals, bone_dqs, vertex_count,
               influence_count, rest_x, rest_y, rest_z, rest_nx, rest_ny, rest_nz, joint, weight,
               grad_t1, grad_t2, implied_last_gradient, out_x, out_y, out_z, out_nx, out_ny, out_nz,
               rest_tc, rest_td, out_tx, out_ty, out_tz, out_cof_tx, out_cof_ty, out_cof_tz,
               out_cof_sx, out_cof_sy, out_cof_sz, out_cof_nx, out_cof_ny, out_cof_nz,
               morph_vertices, morph_dt1, morph_dt2] = job;
  auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  const std::size_t n = vertex_count;
  const bool positions = !out_x.empty() || !out_y.empty() || !out_z.empty();
  const bool normals = !out_nx.empty() || !out_ny.empty() || !out_nz.empty();
  if (!positions && !normals) return fail("no outputs: give positions, normals or both");
  if (normals && !skinning_has_method(skinning, method))
    return fail(std::string(method_name(method)) + " is not a method of " +
                std::string(skinning_description(skinning)));
  if (normals && method_facts(method).source != NormalSource::kSkinningLoop)
    return fail(std::string(method_name(method)) +
                " normals and tangents come from the posed mesh, not the loop");
  if (normals && !positions && !kernel::kernel_has_normals_only(method))
    return fail(std::string(method_name(method)) +
                " writes the positions it skins: give out_x, out_y, out_z");
  if (influence_count < 1 || influence_count > kMaxInfluences)
    return fail("influence_count " + std::to_string(influence_count) + " is outside 1..8");
  const std::size_t slots = n * static_cast<std::size_t>(influence_count);
  if (bones.empty()) return fail("no bones");
  if (rest_x.size() != n || rest_y.size() != n || rest_z.size() != n)
    return fail("rest positions are not vertex_count long");
  if (positions && (out_x.size() != n || out_y.size() != n || out_z.size() != n))
    return fail("output positions are not vertex_count long");
  if (joint.size() != slots || weight.size() != slots)
    return fail("joint/weight spans are not influence_count * vertex_count long");
  if (normals) {
    if (rest_nx.size() != n || rest_ny.size() != n || rest_nz.size() != n)
      return fail("rest normals are not vertex_count long");
    if (out_nx.size() != n || out_ny.size() != n || out_nz.size() != n)
      return fail("output normals are not vertex_count long");
  }
  if (!out_tx.empty() || !out_ty.empty() || !out_tz.empty()) {
    if (!normals) return fail("tangents need the normal outputs");
    if (out_tx.size() != n || out_ty.size() != n || out_tz.size() != n)
      return fail("output tangents are not vertex_count long");
    if (rest_tc.size() != n || rest_td.size() != n)
      return fail("rest tangents are not vertex_count long");
  }
  const std::array<std::span<float>, 9> cofactor = cofactor_outputs(job);
  if (std::any_of(cofactor.begin(), cofactor.end(), [](auto s) { return !s.empty(); })) {
    if (method != NormalMethod::kExact)
      return fail("the normal-map cofactor is computed for the exact method only");
    if (out_tx.empty()) return fail("the normal-map cofactor needs the tangent outputs");
    for (const std::span<float>& s : cofactor)
      if (s.size() != n) return fail("normal-map cofactor outputs are not vertex_count long");
  }
  const std::size_t gradient_slots =
      n * static_cast<std::size_t>(gradient_slot_count(influence_count, implied_last_gradient));
  if (normals && method == NormalMethod::kExact &&
      (grad_t1.size() != gradient_slots || grad_t2.size() != gradient_slots))
    return fail(implied_last_gradient
                    ? "gradient spans are not (influence_count - 1) * vertex_count long"
                    : "gradient spans are not influence_count * vertex_count long");
  if (normals && method == NormalMethod::kEq3 && bone_normals.size() != bones.size())
    return fail("eq3 needs one bone normal matrix per bone");
  const bool dual_quaternion = skinning == SkinningModel::kDualQuaternion;
  if (dual_quaternion && bone_dqs.size() != bones.size())
    return fail("dual quaternion skinning needs one bone dual quaternion per bone");
  for (const BoneMatrix& m : bones)
    if (!finite_matrix(&m.row[0].x, 12)) return fail("a bone matrix is not finite");
  if (normals && method == NormalMethod::kEq3)
    for (const BoneNormalMatrix& m : bone_normals)
      if (!finite_matrix(&m.inverse_transpose[0].x, 9))
        return fail("a bone normal matrix is not finite");
  static_assert(sizeof(BoneDualQuaternion) == kernel::kDualQuaternionElements * sizeof(float));
  if (dual_quaternion) {
    for (const BoneDualQuaternion& q : bone_dqs) {
      if (!finite_matrix(&q.real.x, kernel::kDualQuaternionElements))
        return fail("a bone dual quaternion is not finite");
      if (!symmetric(q.scale_shear)) return fail("a bone's scale/shear is not symmetric");
    }
  }
  if (!cpu_supports(kernel))
    return fail("kernel " + std::string(kernel_name(kernel)) + " is not supported by this CPU");
  if (kernel == SkinningKernel::kAvx512 && bones.size() > kAvx512MaxBones)
    return fail("kernel avx512 takes at most " + std::to_string(kAvx512MaxBones) + " bones, not " +
                std::to_string(bones.size()));
  if (morph_dt1.size() != morph_vertices.size() || morph_dt2.size() != morph_vertices.size())
    return fail("morph spans are not morph_vertices long");
  for (std::size_t i = 0; i < morph_vertices.size(); ++i) {
    if (morph_vertices[i] >= n || (i > 0 && !(morph_vertices[i] > morph_vertices[i - 1])))
      return fail("morph vertices are not ascending vertex indices");
    const glm::vec3 a = morph_dt1[i], b = morph_dt2[i];
    if (!std::isfinite(a.x + a.y + a.z + b.x + b.y + b.z))
      return fail("a morph derivative is not finite");
  }
  if (begin > end || end > n) return fail("vertex range outside the mesh");
  uint16_t max_joint = 0;
  for (int k = 0; k < influence_count && end > begin; ++k)
    max_joint = std::max(max_joint, max_joint_index(joint.data() + k * n + begin, end - begin));
  if (end > begin && max_joint >= bones.size())
    return fail("joint index " + std::to_string(max_joint) + " is outside the " +
                std::to_string(bones.size()) + " bones");
  return true;
}

bool SkinningJob::Validate(std::string* why) const {
  return validate_job(*this, 0, vertex_count, why);
}

bool SkinningJob::Run(SkinningCounters* counters) const {
  return Run(0, vertex_count, counters);
}

bool SkinningJob::Run(std::size_t begin, std::size_t end, SkinningCounters* counters) const {
  if (!validate_job(*this, begin, end, nullptr)) return false;
  const bool positions = !out_x.empty(), normals = !out_nx.empty();
  // The kernel writes the tangents where it can (exact LBS) unless the scalar pass runs anyway
  // for the normal-map cofactor; the scalar pass then redoes only those it left at zero.
  const bool kernel_tangents =
      !out_tx.empty() && out_cof_tx.empty() && kernel::kernel_has_tangents(skinning, method);
  const KernelArgs args{
      &bones.data()->row[0].x,
      bone_normals.empty() ? nullptr : &bone_normals.data()->inverse_transpose[0].x,
      bone_dqs.empty() ? nullptr : &bone_dqs.data()->real.x,
      bones.size(),
      rest_x.data(),
      rest_y.data(),
      rest_z.data(),
      normals ? rest_nx.data() : nullptr,
      normals ? rest_ny.data() : nullptr,
      normals ? rest_nz.data() : nullptr,
      joint.data(),
      weight.data(),
      normals && method == NormalMethod::kExact ? grad_t1.data() : nullptr,
      normals && method == NormalMethod::kExact ? grad_t2.data() : nullptr,
      positions ? out_x.data() : nullptr,
      positions ? out_y.data() : nullptr,
      positions ? out_z.data() : nullptr,
      normals ? out_nx.data() : nullptr,
      normals ? out_ny.data() : nullptr,
      normals ? out_nz.data() : nullptr,
      vertex_count,
      implied_last_gradient,
      vertex_count >= kStreamVertices,
      kernel_tangents ? rest_tc.data() : nullptr,
      kernel_tangents ? rest_td.data() : nullptr,
      kernel_tangents ? out_tx.data() : nullptr,
      kernel_tangents ? out_ty.data() : nullptr,
      kernel_tangents ? out_tz.data() : nullptr};
  const SkinningKernel chosen =
      kernel == SkinningKernel::kAuto ? auto_kernel(bones.size()) : kernel;
  std::size_t bad =
      chosen == SkinningKernel::kAvx512
          ? kernel::skin_avx512(skinning, args, influence_count, method, begin, end)
          : kernel::skin_portable(chosen, skinning, args, influence_count, method, begin, end);
  // A morphed rest surface: its vertices' exact normals from the corrected J, then every normal
  // left at zero (the loop's, or the morph pass's) takes its fallback chain, counted once.
  const MorphArgs morph{morph_vertices, morph_dt1, morph_dt2};
  const bool morphed = normals && method == NormalMethod::kExact && !morph_vertices.empty();
  if (morphed) {
    morph_exact_pass(args, nullptr, skinning, influence_count, morph, begin, end);
    bad = 0;
    for (std::size_t v = begin; v < end; ++v)
      bad += out_nx[v] == 0.0f && out_ny[v] == 0.0f && out_nz[v] == 0.0f;
  }
  if (bad > 0) fix_zero_normals(args, skinning, influence_count, method, begin, end);
  std::size_t tangent_fallbacks = 0, scalar_tangents = 0;
  if (!out_tx.empty()) {
    const TangentArgs tangents = tangent_args(*this);
    // The vertices outside the morph's (all without a morph) by the usual passes, in the runs
    // between morph vertices; the morph's by the morph pass, from the corrected J.
    std::span<const uint32_t> region = morphed ? morph_vertices : std::span<const uint32_t>{};
    auto next = std::lower_bound(region.begin(), region.end(), begin);
    for (std::size_t from = begin; from < end;) {
      const std::size_t to = next != region.end() && *next < end ? *next : end;
      if (!kernel_tangents) {
        tangent_fallbacks +=
            posed_tangents(args, tangents, skinning, influence_count, method, from, to);
        scalar_tangents += to - from;
      } else {
        for (std::size_t v = from; v < to; ++v)
          if (out_tx[v] == 0.0f && out_ty[v] == 0.0f && out_tz[v] == 0.0f) {
            tangent_fallbacks +=
                posed_tangents(args, tangents, skinning, influence_count, method, v, v + 1);
            ++scalar_tangents;
          }
      }
      from = to + (to < end ? 1 : 0);  // past the morph vertex
      if (next != region.end() && *next < end) ++next;
    }
    if (morphed) {
      tangent_fallbacks +=
          morph_exact_pass(args, &tangents, skinning, influence_count, morph, begin, end);
      scalar_tangents +=
          static_cast<std::size_t>(std::lower_bound(region.begin(), region.end(), end) -
                                   std::lower_bound(region.begin(), region.end(), begin));
    }
  }
  if (counters) {
    counters->fallback_vertices += bad;
    counters->tangent_fallback_vertices += tangent_fallbacks;
    counters->scalar_tangent_vertices += scalar_tangents;
    counters->kernel = chosen;
  }
  return true;
}

void compute_bone_normals(std::span<const BoneMatrix> bones, std::span<BoneNormalMatrix> out) {
  const std::size_t count = std::min(bones.size(), out.size());
  for (std::size_t i = 0; i < count; ++i) {
    glm::dmat3 m;  // column-major: m[c][r]
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[c][r] = bones[i].row[r][c];
    // cof(M) = det(M) M^{-T}; columns: c1 x c2, c2 x c0, c0 x c1.
    const glm::dmat3 cof(glm::cross(m[1], m[2]), glm::cross(m[2], m[0]), glm::cross(m[0], m[1]));
    const double det = glm::dot(m[0], cof[0]);
    double norm2 = 0.0;
    for (int c = 0; c < 3; ++c) norm2 += glm::dot(m[c], m[c]);
    const double norm3 = norm2 * std::sqrt(norm2);
    const bool singular = !(std::abs(det) > 1e-12 * norm3);
    out[i].inverse_transpose = glm::mat3(singular ? cof : cof / det);
  }
}

}  // namespace skinray
