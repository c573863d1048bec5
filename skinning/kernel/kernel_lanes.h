// What every skinning model of the loop shares (skinning_kernel.h): the kernel's raw inputs,
// the lane operations, small vectors, the fallback test and the per-vertex formulas that more
// than one model uses. Internal to skinning/: included by the kernel headers only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "skinning/character.h"
#include "skinning/cpu_features.h"
#include "skinning/degenerate_normal.h"
#include "skinning/normal_methods.h"

namespace skinray::kernel {

// Raw pointers for the hot loop. Bones: 12 floats each (rows of the 3x4 matrix); bone normal
// matrices: 9 floats each (column-major 3x3); bone dual quaternions: BoneDualQuaternion's 17.
// Per-influence arrays: slot k of vertex v at k * stride + v; ga, gb one slot shorter when
// implied_last_gradient.
struct KernelArgs {
  const float* bones;
  const float* bone_normals;
  const float* bone_dqs;  // dual quaternion skinning: kDualQuaternionElements floats per bone
  std::size_t bone_count;
  const float *x, *y, *z, *nx, *ny, *nz;
  const uint16_t* joint;
  const float *weight, *ga, *gb;
  float *ox, *oy, *oz, *onx, *ony, *onz;
  std::size_t stride;
  bool implied_last_gradient;  // the last slot's a, b are minus the sums of the others'
  bool stream;  // streaming (non-temporal) stores: outputs too large to stay in cache
  // Tangent kernels (WithTangents): the rest tangent t = tc t1 + td t2 and the posed unit
  // tangents; null otherwise.
  const float *tc = nullptr, *td = nullptr;
  float *otx = nullptr, *oty = nullptr, *otz = nullptr;
};

// The per-lane operations whose spelling differs between lane types; specialized for __m512 in
// avx512_kernels.cpp.
template <class L>
struct Lane;

template <class T>
struct ScalarLane {
  using Mask = bool;
  [[gnu::always_inline]] static T splat(float value) { return T(value); }
  [[gnu::always_inline]] static Mask greater(T a, T b) { return a > b; }
  [[gnu::always_inline]] static Mask nonnegative(T a) { return a >= T(0); }
  // `&`, not `&&`: no branch in the loop.
  [[gnu::always_inline]] static Mask both(Mask a, Mask b) { return a & b; }
  [[gnu::always_inline]] static T select(Mask m, T a, T b) { return m ? a : b; }
  // A select, not a product, so that a NaN value is written as 0 too.
  [[gnu::always_inline]] static T zero_unless(Mask m, T a) { return m ? a : T(0); }
  [[gnu::always_inline]] static T max(T a, T b) { return std::max(a, b); }
  [[gnu::always_inline]] static T reciprocal(T a) { return T(1) / a; }
  [[gnu::always_inline]] static T reciprocal_sqrt(T a) { return T(1) / std::sqrt(a); }
};
template <>
struct Lane<float> : ScalarLane<float> {};
template <>
struct Lane<double> : ScalarLane<double> {};

template <class L>
struct Vec3 {
  L x, y, z;
};

// A normal before normalization and |n|^2 of a well-conditioned result (the fallback test).
template <class L>
struct NormalSample {
  L n0, n1, n2, scale2;
};

// The fallback test of skinning_job.h: |n|^2 above kZeroNormalLength2 and above
// kDegenerateSine2 times the well-conditioned |n|^2. False for NaN. The one place for both.
template <class L>
[[gnu::always_inline]] inline typename Lane<L>::Mask normal_is_defined(L len2, L scale2) {
  using Ops = Lane<L>;
  return Ops::both(Ops::greater(len2, Ops::splat(kZeroNormalLength2)),
                   Ops::greater(len2, Ops::splat(kDegenerateSine2) * scale2));
}

// Slot s's gradient scalars (a, b) = (g . t1, g . t2): loaded, or for the implied last slot
// (`Implied && last`) minus the sums of the others'; the running sums `sa`, `sb` add them.
template <bool Implied, class L, class Io>
[[gnu::always_inline]] inline void gradient_scalars(const Io& io, std::size_t s, bool last, L& sa,
                                                    L& sb, L& a, L& b) {
  if (Implied && last)
    a = -sa, b = -sb;
  else
    a = io.load(io.args.ga, s), b = io.load(io.args.gb, s);
  sa += a, sb += b;
}

// The right-handed orthonormal frame (t1, t2) of a unit normal n, t1 x t2 = n: rest
// preparation's tangent_frame(), written over lanes so that it vectorizes (the gradient scalars
// a_i = g_i . t1, b_i = g_i . t2 are relative to this frame).
template <class L>
[[gnu::always_inline]] inline void rest_tangent_frame(const Vec3<L>& n, Vec3<L>& t1, Vec3<L>& t2) {
  using Ops = Lane<L>;
  const L sign = Ops::select(Ops::nonnegative(n.z), Ops::splat(1.0f), Ops::splat(-1.0f));
  const L fa = -Ops::reciprocal(sign + n.z);
  const L fb = n.x * n.y * fa;
  t1 = {Ops::splat(1.0f) + sign * n.x * n.x * fa, sign * fb, -sign * n.x};
  t2 = {fb, sign + n.y * n.y * fa, -n.y};
}

// cof(A) n = n.x (c1 x c2) + n.y (c2 x c0) + n.z (c0 x c1), c_j the columns of A (a[row][col]):
// equal to (A t1) x (A t2) for t1 x t2 = n, without the frame; det(A) A^{-T} n.
template <class L>
[[gnu::always_inline]] inline Vec3<L> cofactor_times(const L (&a)[3][3], const Vec3<L>& n) {
  return {n.x * (a[1][1] * a[2][2] - a[2][1] * a[1][2]) +
              n.y * (a[1][2] * a[2][0] - a[2][2] * a[1][0]) +
              n.z * (a[1][0] * a[2][1] - a[2][0] * a[1][1]),
          n.x * (a[2][1] * a[0][2] - a[0][1] * a[2][2]) +
              n.y * (a[2][2] * a[0][0] - a[0][2] * a[2][0]) +
              n.z * (a[2][0] * a[0][1] - a[0][0] * a[2][1]),
          n.x * (a[0][1] * a[1][2] - a[1][1] * a[0][2]) +
              n.y * (a[0][2] * a[1][0] - a[1][2] * a[0][0]) +
              n.z * (a[0][0] * a[1][1] - a[1][0] * a[0][1])};
}

template <class L>
[[gnu::always_inline]] inline Vec3<L> cross(const Vec3<L>& a, const Vec3<L>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <class L>
[[gnu::always_inline]] inline L dot(const Vec3<L>& a, const Vec3<L>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

// Sum of squares, row by row.
template <class L>
[[gnu::always_inline]] inline L frobenius2(const L (&m)[3][3]) {
  return m[0][0] * m[0][0] + m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][0] * m[1][0] +
         m[1][1] * m[1][1] + m[1][2] * m[1][2] + m[2][0] * m[2][0] + m[2][1] * m[2][1] +
         m[2][2] * m[2][2];
}

}  // namespace skinray::kernel
