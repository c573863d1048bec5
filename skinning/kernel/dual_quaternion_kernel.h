// Dual quaternion skinning (Kavan, Collins, Zara, O'Sullivan 2008) as a model of the skinning
// loop (skinning_kernel.h), beside LinearBlend: the same interface (Sums, add_influence(),
// position(), normal()), over the same lanes. The math, and the derivation of the exact normal,
// are in skinning/README.md ("Dual quaternion skinning"). Internal to skinning/.
#pragma once

#include <cstddef>

#include "skinning/kernel/kernel_lanes.h"

namespace skinray::kernel {

// Quaternions over lanes as (x, y, z, w).
template <class L>
[[gnu::always_inline]] inline L dot4(const L (&a)[4], const L (&b)[4]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

// The vector part of X Y*: y_w X - x_w Y - X x Y (vectors of X and Y).
template <class L>
[[gnu::always_inline]] inline Vec3<L> vec_times_conjugate(const L (&x)[4], const L (&y)[4]) {
  const Vec3<L> xv{x[0], x[1], x[2]}, yv{y[0], y[1], y[2]};
  const Vec3<L> c = cross(xv, yv);
  return {y[3] * xv.x - x[3] * yv.x - c.x, y[3] * xv.y - x[3] * yv.y - c.y,
          y[3] * xv.z - x[3] * yv.z - c.z};
}

// The vector part of D u R* for a pure quaternion u: with P = D u = (d_w u + D x u, -D . u),
// vec(P R*). For D = R it is R u R* = |R|^2 rot(R) u.
template <class L>
[[gnu::always_inline]] inline Vec3<L> vec_sandwich(const L (&d)[4], const Vec3<L>& u,
                                                   const L (&r)[4]) {
  const Vec3<L> dv{d[0], d[1], d[2]};
  const Vec3<L> c = cross(dv, u);
  const L p[4] = {d[3] * u.x + c.x, d[3] * u.y + c.y, d[3] * u.z + c.z, -dot(dv, u)};
  return vec_times_conjugate(p, r);
}

// |q|^2 rot(q) as a matrix (m[row][column]): R v = q v q* for any v at 9 multiply-adds.
template <class L>
[[gnu::always_inline]] inline void scaled_rotation(const L (&q)[4], L (&m)[3][3]) {
  const L x = q[0], y = q[1], z = q[2], w = q[3];
  const L xx = x * x, yy = y * y, zz = z * z, ww = w * w;
  const L x2 = x + x, y2 = y + y, z2 = z + z;
  const L xy = x2 * y, xz = x2 * z, yz = y2 * z, wx = x2 * w, wy = y2 * w, wz = z2 * w;
  const L d = ww - yy - zz + xx;
  m[0][0] = d, m[0][1] = xy - wz, m[0][2] = xz + wy;
  m[1][0] = xy + wz, m[1][1] = ww - xx - zz + yy, m[1][2] = yz - wx;
  m[2][0] = xz - wy, m[2][1] = yz + wx, m[2][2] = ww - xx - yy + zz;
}

// A symmetric 3x3 matrix from its lower triangle (00, 10, 20, 11, 21, 22), m[row][column].
template <class L>
[[gnu::always_inline]] inline void expand_symmetric(const L (&s)[6], L (&m)[3][3]) {
  m[0][0] = s[0], m[0][1] = s[1], m[0][2] = s[2];
  m[1][0] = s[1], m[1][1] = s[3], m[1][2] = s[4];
  m[2][0] = s[2], m[2][1] = s[4], m[2][2] = s[5];
}

template <class L>
[[gnu::always_inline]] inline Vec3<L> times(const L (&m)[3][3], const Vec3<L>& v) {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
          m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

// Per bone, BoneDualQuaternion as floats: real x y z w, dual x y z w, S column-major (S is
// symmetric; the loop reads its lower triangle, elements 8, 9, 10, 12, 13 and 16).
inline constexpr int kDualQuaternionElements = 17;
inline constexpr int kScaleShearElement = 8;  // first element of S

// Dual quaternion linear blending with the scale/shear parts blended linearly and applied first:
// u = S v', S = sum_i w_i S_i; b = (r, e) = sum_i s_i w_i q_i, s_i = +-1 so that slot i's real
// part is in the hemisphere of slot 0's (rest preparation sorts slot 0 to the largest weight);
// v = (r u r* + 2 vec(e r*)) / |r|^2, the rigid transform of the normalized b.
// Normal methods: kExact, from the Jacobian of the whole map (weight gradients through S and
// through the normalization of b); kRotation, rot(r) cof(S) n'.
template <NormalMethod M, bool ImpliedLastGradient = false>
struct DualQuaternionBlend {
  static constexpr SkinningModel kSkinning = SkinningModel::kDualQuaternion;
  static constexpr NormalMethod kMethod = M;
  static constexpr bool kNormals = M != NormalMethod::kRecomputed;
  static constexpr bool kGradients = M == NormalMethod::kExact;
  static constexpr bool kImpliedLastGradient = kGradients && ImpliedLastGradient;
  // exact sums db in a second pass over the influences, so that fewer sums are live at once.
  static constexpr bool kSecondPass = kGradients;

  template <class L>
  struct Sums {
    L pivot[4]{};      // slot 0's real part
    L r[4]{}, e[4]{};  // b: real and dual part
    L s[6]{};          // S, lower triangle (expand_symmetric)
    L sa{}, sb{};      // exact: sum a_i, sum b_i (the implied slot)
    L sa2{}, sb2{};    // the same in the second pass
    // Slot k's real part is in slot 0's hemisphere (s_k = +1), for the second pass.
    typename Lane<L>::Mask same_side[kMaxInfluences]{};
    L dr1[4]{}, de1[4]{};  // exact: db along t1, sum_i s_i a_i q_i
    L dr2[4]{}, de2[4]{};  // exact: db along t2, sum_i s_i b_i q_i
    L g1[3]{}, g2[3]{};    // exact: dS along t1, t2 applied to v': sum_i a_i S_i v'
  };

  template <class L, class Io>
  [[gnu::always_inline]] static void add_influence(Sums<L>& sums, const Io& io, int k, bool last,
                                                   std::size_t slot, const Vec3<L>& v) {
    using Ops = Lane<L>;
    const KernelArgs& args = io.args;
    const L w = io.load(args.weight, slot);
    L q[8];
    io.dual_quaternion_elements(k, slot, 0, q);
    L sign = Ops::splat(1.0f);
    if (k == 0) {
      for (int c = 0; c < 4; ++c) sums.pivot[c] = q[c];
    } else {
      const L real[4] = {q[0], q[1], q[2], q[3]};
      sums.same_side[k] = Ops::nonnegative(dot4(real, sums.pivot));
      sign = Ops::select(sums.same_side[k], Ops::splat(1.0f), Ops::splat(-1.0f));
    }
    const L ws = w * sign;
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) sums.r[c] += ws * q[c], sums.e[c] += ws * q[4 + c];
    L ai{}, bi{};
    if constexpr (kGradients) {
      gradient_scalars<kImpliedLastGradient>(io, slot, last, sums.sa, sums.sb, ai, bi);
    }
    // S_i is symmetric: its lower triangle, a column at a time.
    L c0[3], c1[2], c2[1];
    io.dual_quaternion_elements(k, slot, kScaleShearElement, c0);
    io.dual_quaternion_elements(k, slot, kScaleShearElement + 4, c1);
    io.dual_quaternion_elements(k, slot, kScaleShearElement + 8, c2);
    const L lower[6] = {c0[0], c0[1], c0[2], c1[0], c1[1], c2[0]};
#pragma GCC unroll 6
    for (int c = 0; c < 6; ++c) sums.s[c] += w * lower[c];
    if constexpr (kGradients) {
      L m[3][3];
      expand_symmetric(lower, m);
      const Vec3<L> u = times(m, v);  // S_i v'
      sums.g1[0] += ai * u.x, sums.g1[1] += ai * u.y, sums.g1[2] += ai * u.z;
      sums.g2[0] += bi * u.x, sums.g2[1] += bi * u.y, sums.g2[2] += bi * u.z;
    }
  }

  // The second pass of exact: db along t1 and t2.
  template <class L, class Io>
  [[gnu::always_inline]] static void add_influence_derivative(Sums<L>& sums, const Io& io, int k,
                                                              bool last, std::size_t slot) {
    using Ops = Lane<L>;
    L q[8];
    io.dual_quaternion_elements(k, slot, 0, q);
    L ai, bi;
    gradient_scalars<kImpliedLastGradient>(io, slot, last, sums.sa2, sums.sb2, ai, bi);
    if (k != 0)
      ai = Ops::select(sums.same_side[k], ai, -ai), bi = Ops::select(sums.same_side[k], bi, -bi);
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
      sums.dr1[c] += ai * q[c], sums.de1[c] += ai * q[4 + c];
      sums.dr2[c] += bi * q[c], sums.de2[c] += bi * q[4 + c];
    }
  }

  // |r|^2 v = r u r* + 2 vec(e r*).
  template <class L>
  [[gnu::always_inline]] static Vec3<L> scaled_position(const Sums<L>& s, const Vec3<L>& u) {
    L rot[3][3];
    scaled_rotation(s.r, rot);
    const Vec3<L> rotated = times(rot, u);
    const Vec3<L> moved = vec_times_conjugate(s.e, s.r);
    return {rotated.x + 2.0f * moved.x, rotated.y + 2.0f * moved.y, rotated.z + 2.0f * moved.z};
  }

  template <class L>
  [[gnu::always_inline]] static Vec3<L> position(const Sums<L>& s, const Vec3<L>& v) {
    L m[3][3];
    expand_symmetric(s.s, m);
    const Vec3<L> p = scaled_position(s, times(m, v));
    const L inv = Lane<L>::reciprocal(dot4(s.r, s.r));
    return {p.x * inv, p.y * inv, p.z * inv};
  }

  // dS v' = sum_i a_i S_i v' - (sum_i a_i) S v': the derivative of the weights renormalized to sum
  // 1, as rest preparation stores them, where a capped list's gradients do not sum to zero (in db
  // the same correction is a multiple of b, which the degree-0 map ignores). The implied slot
  // makes the sum exactly 0.
  template <class L>
  [[gnu::always_inline]] static void renormalized(const L (&g)[3], L total, const Vec3<L>& u,
                                                  L (&out)[3]) {
    if constexpr (kImpliedLastGradient) {
      out[0] = g[0], out[1] = g[1], out[2] = g[2];
    } else {
      out[0] = g[0] - total * u.x, out[1] = g[1] - total * u.y, out[2] = g[2] - total * u.z;
    }
  }

  // |r|^2 J t for a rest tangent t: with db = (dr, de) = sum_i s_i (g_i . t) q_i and
  // du = S t + dS v', r du r* + 2 vec(dr u r*) + 2 vec(de r* + e dr*) - 2 (r . dr) v.
  template <class L>
  [[gnu::always_inline]] static Vec3<L> scaled_jacobian(const Sums<L>& s, const Vec3<L>& u,
                                                        const Vec3<L>& p, const Vec3<L>& t,
                                                        const L (&g)[3], const L (&dr)[4],
                                                        const L (&de)[4]) {
    L m[3][3], rot[3][3];
    expand_symmetric(s.s, m);
    scaled_rotation(s.r, rot);
    const Vec3<L> st = times(m, t);
    const Vec3<L> du{st.x + g[0], st.y + g[1], st.z + g[2]};
    const Vec3<L> a = times(rot, du);
    const Vec3<L> b = vec_sandwich(dr, u, s.r);
    const Vec3<L> c = vec_times_conjugate(de, s.r);
    const Vec3<L> d = vec_times_conjugate(s.e, dr);
    const L f = 2.0f * dot4(s.r, dr);
    return {a.x + 2.0f * (b.x + c.x + d.x) - f * p.x, a.y + 2.0f * (b.y + c.y + d.y) - f * p.y,
            a.z + 2.0f * (b.z + c.z + d.z) - f * p.z};
  }

  // exact: |r|^2 J t1 and |r|^2 J t2 for the rest frame (t1, t2) = tangent_frame(n').
  template <class L>
  [[gnu::always_inline]] static void jacobian_frame(const Sums<L>& s, const Vec3<L>& v,
                                                    const Vec3<L>& p, const Vec3<L>& rest_n,
                                                    Vec3<L>& j1, Vec3<L>& j2) {
    Vec3<L> t1, t2;
    rest_tangent_frame(rest_n, t1, t2);
    L m[3][3];
    expand_symmetric(s.s, m);
    const Vec3<L> u = times(m, v);
    L g1[3], g2[3];
    renormalized(s.g1, s.sa, u, g1), renormalized(s.g2, s.sb, u, g2);
    j1 = scaled_jacobian(s, u, p, t1, g1, s.dr1, s.de1);
    j2 = scaled_jacobian(s, u, p, t2, g2, s.dr2, s.de2);
  }

  // The method's posed tangent direction (not normalized) for the rest tangent
  // t = c t1 + d t2: exact J t (= c J t1 + d J t2, J being linear), rotation the blended
  // rotation of S t (what engines do).
  template <class L>
  [[gnu::always_inline]] static Vec3<L> tangent(const Sums<L>& s, const Vec3<L>& v,
                                                const Vec3<L>& p, const Vec3<L>& rest_n, L c, L d) {
    if constexpr (M == NormalMethod::kExact) {
      Vec3<L> j1, j2;
      jacobian_frame(s, v, p, rest_n, j1, j2);
      return {c * j1.x + d * j2.x, c * j1.y + d * j2.y, c * j1.z + d * j2.z};
    } else {
      Vec3<L> t1, t2;
      rest_tangent_frame(rest_n, t1, t2);
      L m[3][3], rot[3][3];
      expand_symmetric(s.s, m);
      scaled_rotation(s.r, rot);
      return times(
          rot, times(m, Vec3<L>{c * t1.x + d * t2.x, c * t1.y + d * t2.y, c * t1.z + d * t2.z}));
    }
  }

  // The method's normal at rest position v (posed: p) with rest normal n'.
  template <class L>
  [[gnu::always_inline]] static NormalSample<L> normal(const Sums<L>& s, const Vec3<L>& v,
                                                       const Vec3<L>& p, const Vec3<L>& rest_n) {
    if constexpr (M == NormalMethod::kExact) {
      Vec3<L> j1, j2;
      jacobian_frame(s, v, p, rest_n, j1, j2);
      const Vec3<L> n = cross(j1, j2);
      return {n.x, n.y, n.z, dot(j1, j1) * dot(j2, j2)};
    } else {  // kRotation
      const L n2 = dot4(s.r, s.r);
      L m[3][3], rot[3][3];
      expand_symmetric(s.s, m);
      scaled_rotation(s.r, rot);
      const L f2 = frobenius2(m);
      const Vec3<L> n = times(rot, cofactor_times(m, rest_n));
      return {n.x, n.y, n.z, (n2 * f2) * (n2 * f2)};
    }
  }
};

}  // namespace skinray::kernel
