// The skinning loop body, written once over a lane type L: float (the portable loop, which GCC
// vectorizes across vertices), __m512 (the AVX-512 kernel, 16 vertices a step, in
// avx512_kernels.cpp) and double (the fallback chain's re-evaluation of one vertex). The
// arithmetic is shared (GCC's vector extensions give __m512 the scalar operators, and
// -ffp-contract=fast fuses the same multiply-adds in each), so every kernel computes each lane
// in the same order; what differs is spelled by Lane<L> (selects, compares, reciprocals) and by
// the kernel's Io (how inputs are loaded, bone matrices fetched and outputs stored).
//
// The axes: a skinning model (LinearBlend<M>, templated over its normal method M) supplies the
// per-influence sums, the position and the normal formulas; an Io supplies memory access;
// skin_lanes() ties them together. Internal to skinning/: included by the kernel sources only.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "skinning/kernel/dual_quaternion_kernel.h"
#include "skinning/kernel/kernel_lanes.h"
#include "skinning/kernel/kernels.h"

namespace skinray::kernel {

// Linear blend skinning (skinning/README.md) with normal method M. Per influence i with weight w_i
// and bone M_i = [Mbar_i | t_i]: A = sum w_i Mbar_i, b = sum w_i t_i, position A v' + b; exact also
// sums a_i p_i, b_i p_i, a_i, b_i (p_i = M_i v'); eq3 sums w_i Mbar_i^{-T}. ImpliedLastGradient
// (exact only): the last slot's a_i, b_i are not loaded but minus the sums of the others'.
template <NormalMethod M, bool ImpliedLastGradient = false>
struct LinearBlend {
  static constexpr SkinningModel kSkinning = SkinningModel::kLinearBlend;
  static constexpr NormalMethod kMethod = M;
  static constexpr bool kNormals = M != NormalMethod::kRecomputed;
  static constexpr bool kGradients = M == NormalMethod::kExact;
  static constexpr bool kBoneNormals = M == NormalMethod::kEq3;
  static constexpr bool kImpliedLastGradient = kGradients && ImpliedLastGradient;
  static constexpr bool kSecondPass = false;  // add_influence() does all

  template <class L>
  struct Sums {
    L a[3][3]{}, b[3]{};             // A (row r, column c) and b
    L s1[3]{}, s2[3]{}, sa{}, sb{};  // exact
    L q[3][3]{};                     // eq3: column c, row r
  };

  // Influence k (slot s; `last`: the last slot) of the lanes' vertices at rest position `v`.
  // Bone rows are fetched one at a time so that only one row is live (the AVX-512 exact kernel
  // needs ~30 registers).
  template <class L, class Io>
  [[gnu::always_inline]] static void add_influence(Sums<L>& sums, const Io& io, int k, bool last,
                                                   std::size_t s, const Vec3<L>& v) {
    const KernelArgs& args = io.args;
    const L w = io.load(args.weight, s);
    L ai{}, bi{};
    if constexpr (kGradients) {
      // The implied slot makes sa and sb exactly 0: sum_i a_i (p_i - v) is then
      // sum_{i<K} a_i (p_i - p_K), with nothing dropped.
      gradient_scalars<kImpliedLastGradient>(io, s, last, sums.sa, sums.sb, ai, bi);
    }
#pragma GCC unroll 3
    for (int r = 0; r < 3; ++r) {
      L m[4];
      io.bone_row(k, s, r, m);
      sums.a[r][0] += w * m[0], sums.a[r][1] += w * m[1], sums.a[r][2] += w * m[2];
      sums.b[r] += w * m[3];
      if constexpr (kGradients) {
        const L p = m[0] * v.x + m[1] * v.y + m[2] * v.z + m[3];
        sums.s1[r] += ai * p, sums.s2[r] += bi * p;
      }
    }
    if constexpr (kBoneNormals) {
#pragma GCC unroll 3
      for (int c = 0; c < 3; ++c) {
        L q[3];
        io.normal_column(k, s, c, q);
        sums.q[c][0] += w * q[0], sums.q[c][1] += w * q[1], sums.q[c][2] += w * q[2];
      }
    }
  }

  template <class L>
  [[gnu::always_inline]] static Vec3<L> position(const Sums<L>& s, const Vec3<L>& v) {
    const auto& a = s.a;
    return {a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z + s.b[0],
            a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z + s.b[1],
            a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z + s.b[2]};
  }

  // The method's normal formula, at posed position p with rest normal (rx, ry, rz) (the rest
  // position is the interface's; linear blend needs none).
  template <class L>
  [[gnu::always_inline]] static NormalSample<L> normal(const Sums<L>& s, const Vec3<L>&,
                                                       const Vec3<L>& p, const Vec3<L>& rest_n) {
    const L rx = rest_n.x, ry = rest_n.y, rz = rest_n.z;
    const L a00 = s.a[0][0], a01 = s.a[0][1], a02 = s.a[0][2];
    const L a10 = s.a[1][0], a11 = s.a[1][1], a12 = s.a[1][2];
    const L a20 = s.a[2][0], a21 = s.a[2][1], a22 = s.a[2][2];
    if constexpr (M == NormalMethod::kExact) {
      Vec3<L> j1, j2;
      jacobian_frame(s, p, rest_n, j1, j2);
      const Vec3<L> n = cross(j1, j2);
      return {n.x, n.y, n.z, dot(j1, j1) * dot(j2, j2)};
    } else if constexpr (M == NormalMethod::kEq2) {
      const L f2 = frobenius2(s.a);
      const Vec3<L> n = cofactor_times(s.a, rest_n);
      return {n.x, n.y, n.z, f2 * f2};
    } else if constexpr (M == NormalMethod::kEq3) {
      const auto& q = s.q;
      return {q[0][0] * rx + q[1][0] * ry + q[2][0] * rz,
              q[0][1] * rx + q[1][1] * ry + q[2][1] * rz,
              q[0][2] * rx + q[1][2] * ry + q[2][2] * rz, frobenius2(q)};
    } else {  // kBlended
      return {a00 * rx + a01 * ry + a02 * rz, a10 * rx + a11 * ry + a12 * rz,
              a20 * rx + a21 * ry + a22 * rz, frobenius2(s.a)};
    }
  }

  // exact: J t1 and J t2 for the rest frame (t1, t2) = tangent_frame(n'), at posed position p.
  template <class L>
  [[gnu::always_inline]] static void jacobian_frame(const Sums<L>& s, const Vec3<L>& p,
                                                    const Vec3<L>& rest_n, Vec3<L>& j1,
                                                    Vec3<L>& j2) {
    const L a00 = s.a[0][0], a01 = s.a[0][1], a02 = s.a[0][2];
    const L a10 = s.a[1][0], a11 = s.a[1][1], a12 = s.a[1][2];
    const L a20 = s.a[2][0], a21 = s.a[2][1], a22 = s.a[2][2];
    Vec3<L> t1, t2;
    rest_tangent_frame(rest_n, t1, t2);
    // J t = A t + sum_i a_i (p_i - v).
    j1 = {a00 * t1.x + a01 * t1.y + a02 * t1.z + moment(s.s1[0], s.sa, p.x),
          a10 * t1.x + a11 * t1.y + a12 * t1.z + moment(s.s1[1], s.sa, p.y),
          a20 * t1.x + a21 * t1.y + a22 * t1.z + moment(s.s1[2], s.sa, p.z)};
    j2 = {a00 * t2.x + a01 * t2.y + a02 * t2.z + moment(s.s2[0], s.sb, p.x),
          a10 * t2.x + a11 * t2.y + a12 * t2.z + moment(s.s2[1], s.sb, p.y),
          a20 * t2.x + a21 * t2.y + a22 * t2.z + moment(s.s2[2], s.sb, p.z)};
  }

  // The method's posed tangent (not normalized) for the rest tangent t = c t1 + d t2: exact J t
  // (= c J t1 + d J t2, J being linear), the others A t (what engines do).
  template <class L>
  [[gnu::always_inline]] static Vec3<L> tangent(const Sums<L>& s, const Vec3<L>&, const Vec3<L>& p,
                                                const Vec3<L>& rest_n, L c, L d) {
    if constexpr (M == NormalMethod::kExact) {
      Vec3<L> j1, j2;
      jacobian_frame(s, p, rest_n, j1, j2);
      return {c * j1.x + d * j2.x, c * j1.y + d * j2.y, c * j1.z + d * j2.z};
    } else {
      Vec3<L> t1, t2;
      rest_tangent_frame(rest_n, t1, t2);
      return times(s.a, Vec3<L>{c * t1.x + d * t2.x, c * t1.y + d * t2.y, c * t1.z + d * t2.z});
    }
  }

  // sum_i a_i (p_i - v) = s1 - sa v, component r; the implied slot makes sa exactly 0, so there
  // the term is left out (6 multiply-adds a vertex).
  template <class L>
  [[gnu::always_inline]] static L moment(L sum, L total, L v_r) {
    if constexpr (kImpliedLastGradient)
      return sum;
    else
      return sum - total * v_r;
  }
};

// A kernel model that also writes the method's posed unit tangent (KernelArgs::otx..):
// Model::tangent() of the same sums, normalized (exact's lies in the normal's plane already),
// (0, 0, 0) where the normal or the tangent is not defined (the job's scalar pass then sets it,
// with its fallback). Built for exact linear blend skinning, whose tangent has a speed target.
template <class Model>
struct WithTangents : Model {
  static constexpr bool kTangents = true;
};
template <class Model>
inline constexpr bool kKernelTangents = requires {
  Model::kTangents;
};

// A kernel model that writes the method's normals but not the positions (KernelOutputs::
// kNormalsOnly): an earlier run of the frame wrote them. KernelArgs::ox.. are then null.
template <class Model>
struct NormalsOnly : Model {
  static constexpr bool kNoPositions = true;
};
template <class Model>
inline constexpr bool kKernelPositions = !requires {
  Model::kNoPositions;
};

// The sums of K influences of the lanes' vertices starting at v: add_influence() for each, then,
// for a model with kSecondPass, add_influence_derivative() for each (fewer sums live at once).
template <int K, class Model, class Io, class L = typename Io::Lane>
[[gnu::always_inline]] inline typename Model::template Sums<L> influence_sums(const Io& io,
                                                                              std::size_t v,
                                                                              const Vec3<L>& rest) {
  typename Model::template Sums<L> sums;
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k)
    Model::add_influence(sums, io, k, k == K - 1, k * io.args.stride + v, rest);
  if constexpr (Model::kSecondPass) {
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k)
      Model::add_influence_derivative(sums, io, k, k == K - 1, k * io.args.stride + v);
  }
  return sums;
}

// Skins the lanes' vertices starting at v: writes positions (unless NormalsOnly) and (unless the
// model has none) unit normals, a zero-length one as (0, 0, 0). Returns the lanes whose normal
// is defined.
template <int K, class Model, class Io>
[[gnu::always_inline]] inline auto skin_lanes(const Io& io, std::size_t v) {
  using L = typename Io::Lane;
  using Ops = Lane<L>;
  const KernelArgs& a = io.args;
  const Vec3<L> rest{io.load(a.x, v), io.load(a.y, v), io.load(a.z, v)};
  const auto sums = influence_sums<K, Model>(io, v, rest);
  const Vec3<L> p = Model::position(sums, rest);
  if constexpr (kKernelPositions<Model>)
    io.store(a.ox, v, p.x), io.store(a.oy, v, p.y), io.store(a.oz, v, p.z);
  if constexpr (!Model::kNormals) {
    return io.all_lanes();
  } else {
    const Vec3<L> rest_n{io.load(a.nx, v), io.load(a.ny, v), io.load(a.nz, v)};
    const NormalSample<L> n = Model::normal(sums, rest, p, rest_n);
    const L len2 = n.n0 * n.n0 + n.n1 * n.n1 + n.n2 * n.n2;
    const auto ok = normal_is_defined(len2, n.scale2);
    const L inv = Ops::reciprocal_sqrt(Ops::max(len2, Ops::splat(kZeroNormalLength2)));
    io.store(a.onx, v, Ops::zero_unless(ok, n.n0 * inv));
    io.store(a.ony, v, Ops::zero_unless(ok, n.n1 * inv));
    io.store(a.onz, v, Ops::zero_unless(ok, n.n2 * inv));
    if constexpr (kKernelTangents<Model>) {
      // project_tangent() (tangent_projection.h) over lanes. Exact's J t lies in the plane of
      // J t1 and J t2 already (skinning/README.md, "Tangent frames"): nothing to project off,
      // so only the zero test and the normalization remain.
      static_assert(Model::kMethod == NormalMethod::kExact);
      const Vec3<L> t = Model::tangent(sums, rest, p, rest_n, io.load(a.tc, v), io.load(a.td, v));
      const L tx = t.x, ty = t.y, tz = t.z;
      const L t2 = tx * tx + ty * ty + tz * tz;
      // Not zero and finite (the relative half of the test holds for any finite t2).
      const auto tangent_ok = Ops::both(ok, normal_is_defined(t2, t2));
      const L tinv = Ops::reciprocal_sqrt(Ops::max(t2, Ops::splat(kZeroNormalLength2)));
      io.store(a.otx, v, Ops::zero_unless(tangent_ok, tx * tinv));
      io.store(a.oty, v, Ops::zero_unless(tangent_ok, ty * tinv));
      io.store(a.otz, v, Ops::zero_unless(tangent_ok, tz * tinv));
    }
    return ok;
  }
}

// Memory access of one vertex (the portable loop in float, the fallback in double). An int
// element index (not a pointer plus offset) lets GCC emit gathers.
template <class L>
struct ScalarIo {
  using Lane = L;
  const KernelArgs& args;
  [[gnu::always_inline]] L load(const float* p, std::size_t i) const { return p[i]; }
  [[gnu::always_inline]] void store(float* p, std::size_t i, L value) const { p[i] = value; }
  [[gnu::always_inline]] bool all_lanes() const { return true; }
  [[gnu::always_inline]] void bone_row(int, std::size_t s, int r, L (&m)[4]) const {
    const int j = 12 * static_cast<int>(args.joint[s]) + 4 * r;
    m[0] = args.bones[j], m[1] = args.bones[j + 1], m[2] = args.bones[j + 2];
    m[3] = args.bones[j + 3];
  }
  [[gnu::always_inline]] void normal_column(int, std::size_t s, int c, L (&q)[3]) const {
    const int i = 9 * static_cast<int>(args.joint[s]) + 3 * c;
    q[0] = args.bone_normals[i], q[1] = args.bone_normals[i + 1], q[2] = args.bone_normals[i + 2];
  }
  template <int N>
  [[gnu::always_inline]] void dual_quaternion_elements(int, std::size_t s, int first,
                                                       L (&q)[N]) const {
    const int i = kDualQuaternionElements * static_cast<int>(args.joint[s]) + first;
#pragma GCC unroll 8
    for (int c = 0; c < N; ++c) q[c] = args.bone_dqs[i + c];
  }
};

// The portable loop over vertices [begin, end) as scalar code over struct-of-arrays, so that the
// compiler vectorizes it across vertices (bone reads become gathers). Returns how many normals
// were left at (0, 0, 0).
template <int K, class Model>
[[gnu::always_inline]] inline std::size_t portable_loop(const KernelArgs& args, std::size_t begin,
                                                        std::size_t end) {
  // A local copy: no store can then change a pointer, so they stay in registers (with the tangent
  // outputs GCC otherwise reloads them each iteration and does not vectorize).
  const KernelArgs local = args;
  const ScalarIo<float> io{local};
  std::size_t bad = 0;
  // Outputs never alias inputs.
#pragma GCC ivdep
  for (std::size_t v = begin; v < end; ++v) bad += skin_lanes<K, Model>(io, v) ? 0 : 1;
  return bad;
}

// Calls f.template operator()<K, M>() for a run-time influence count and method.
template <class F>
decltype(auto) with_kernel_params(int k, NormalMethod method, F&& f) {
  using R = decltype(f.template operator()<1, NormalMethod::kExact>());
  return [&]<int... I>(std::integer_sequence<int, I...>) {
    R result{};
    const auto for_k = [&]<int K>(std::integral_constant<int, K>) {
      [&]<std::size_t... J>(std::index_sequence<J...>) {
        ((method == kAllMethods[J] ? (void)(result = f.template operator()<K, kAllMethods[J]>())
                                   : (void)0),
         ...);
      }
      (std::make_index_sequence<kMethodCount>{});
    };
    ((k == I + 1 ? for_k(std::integral_constant<int, I + 1>{}) : (void)0), ...);
    return result;
  }
  (std::make_integer_sequence<int, kMaxInfluences>{});
}

// A table of one kernel function per influence count K and variant of a model family
// (LinearBlend, DualQuaternionBlend), indexed [K - 1][variant_index()]:
// &Kernel<K, Model<M, implied>>::run (or WithTangents<...>, NormalsOnly<...>), nullptr for a
// method that is not the model's, a tangent or normals-only kernel that is not built
// (kernel_has_tangents, kernel_has_normals_only) or an influence count outside [FirstK, LastK]
// (that of another translation unit, kernels.h).
template <template <int, class> class Kernel, template <NormalMethod, bool> class Model,
          int FirstK = 1, int LastK = kMaxInfluences>
constexpr auto kernel_table() {
  using Fn = decltype(&Kernel<1, Model<NormalMethod::kExact, false>>::run);
  constexpr SkinningModel skinning = Model<NormalMethod::kExact, false>::kSkinning;
  constexpr auto entry = []<int K, NormalMethod M, bool Implied>() -> Fn {
    if constexpr (K >= FirstK && K <= LastK && skinning_has_method(skinning, M))
      return &Kernel<K, Model<M, Implied>>::run;
    else
      return nullptr;
  };
  constexpr auto tangent_entry = []<int K, bool Implied>() -> Fn {
    if constexpr (K >= FirstK && K <= LastK && kernel_has_tangents(skinning, NormalMethod::kExact))
      return &Kernel<K, WithTangents<Model<NormalMethod::kExact, Implied>>>::run;
    else
      return nullptr;
  };
  constexpr auto normals_entry = []<int K, NormalMethod M>() -> Fn {
    if constexpr (K >= FirstK && K <= LastK && skinning_has_method(skinning, M) &&
                  kernel_has_normals_only(M))
      return &Kernel<K, NormalsOnly<Model<M, false>>>::run;
    else
      return nullptr;
  };
  constexpr auto row = [entry, tangent_entry,
                        normals_entry]<int K>(std::integral_constant<int, K>) {
    return [ entry, tangent_entry, normals_entry ]<std::size_t... J>(std::index_sequence<J...>) {
      return std::array<Fn, kVariantCount>{
          entry.template operator()<K, kAllMethods[J], false>()...,
          entry.template operator()<K, NormalMethod::kExact, true>(),
          tangent_entry.template operator()<K, false>(),
          tangent_entry.template operator()<K, true>(),
          normals_entry.template operator()<K, kAllMethods[J]>()...};
    }
    (std::make_index_sequence<kMethodCount>{});
  };
  return []<int... I>(std::integer_sequence<int, I...>, auto make_row) {
    return std::array<std::array<Fn, kVariantCount>, kMaxInfluences>{
        make_row(std::integral_constant<int, I + 1>{})...};
  }
  (std::make_integer_sequence<int, kMaxInfluences>{}, row);
}

}  // namespace skinray::kernel
