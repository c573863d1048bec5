#include "skinning/skinning_job.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace skinray {
namespace {

// Raw pointers for the hot loop. Bones: 12 floats each (rows of the 3x4 matrix); bone normal
// matrices: 9 floats each (column-major 3x3). Per-influence arrays: slot k of vertex v at
// k * stride + v.
struct KernelArgs {
  const float* bones;
  const float* bone_normals;
  const float *x, *y, *z, *nx, *ny, *nz;
  const uint16_t* joint;
  const float *weight, *ga, *gb;
  float *ox, *oy, *oz, *onx, *ony, *onz;
  std::size_t stride;
  bool stream;  // streaming (non-temporal) stores: outputs too large to stay in cache
};

// The loop over vertices [begin, end) for K influences and one method, written as scalar code
// over struct-of-arrays so that the compiler vectorizes it across vertices (bone reads become
// gathers). A zero-length normal is written as (0, 0, 0) and counted; the caller fixes those.
template <int K, NormalMethod M>
[[gnu::always_inline]] inline std::size_t skin_kernel(const KernelArgs& args, std::size_t begin,
                                                      std::size_t end) {
  const float* __restrict bones = args.bones;
  const float* __restrict bone_normals = args.bone_normals;
  const float* __restrict x = args.x;
  const float* __restrict y = args.y;
  const float* __restrict z = args.z;
  const float* __restrict nx = args.nx;
  const float* __restrict ny = args.ny;
  const float* __restrict nz = args.nz;
  const uint16_t* __restrict joint = args.joint;
  const float* __restrict weight = args.weight;
  const float* __restrict ga = args.ga;
  const float* __restrict gb = args.gb;
  float* __restrict ox = args.ox;
  float* __restrict oy = args.oy;
  float* __restrict oz = args.oz;
  float* __restrict onx = args.onx;
  float* __restrict ony = args.ony;
  float* __restrict onz = args.onz;
  const std::size_t stride = args.stride;
  std::size_t bad = 0;
  // Outputs never alias inputs (GCC ignores __restrict on these locals for dependences).
#pragma GCC ivdep
  for (std::size_t v = begin; v < end; ++v) {
    const float vx = x[v], vy = y[v], vz = z[v];
    // A (upper 3x3 of the blended matrix) and b (its translation).
    float a00 = 0, a01 = 0, a02 = 0, a10 = 0, a11 = 0, a12 = 0, a20 = 0, a21 = 0, a22 = 0;
    float b0 = 0, b1 = 0, b2 = 0;
    // exact: sum_i a_i p_i, sum_i b_i p_i, sum_i a_i, sum_i b_i.
    float s1x = 0, s1y = 0, s1z = 0, s2x = 0, s2y = 0, s2z = 0, sa = 0, sb = 0;
    // eq3: sum_i w_i Mbar_i^{-T}, column-major.
    float q00 = 0, q01 = 0, q02 = 0, q10 = 0, q11 = 0, q12 = 0, q20 = 0, q21 = 0, q22 = 0;
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k) {
      const std::size_t s = k * stride + v;
      const float w = weight[s];
      // An int element index (not a pointer plus offset) lets GCC emit gathers.
      const int j = 12 * static_cast<int>(joint[s]);
      const float m0 = bones[j], m1 = bones[j + 1], m2 = bones[j + 2], m3 = bones[j + 3];
      const float m4 = bones[j + 4], m5 = bones[j + 5], m6 = bones[j + 6], m7 = bones[j + 7];
      const float m8 = bones[j + 8], m9 = bones[j + 9], m10 = bones[j + 10], m11 = bones[j + 11];
      a00 += w * m0, a01 += w * m1, a02 += w * m2, b0 += w * m3;
      a10 += w * m4, a11 += w * m5, a12 += w * m6, b1 += w * m7;
      a20 += w * m8, a21 += w * m9, a22 += w * m10, b2 += w * m11;
      if constexpr (M == NormalMethod::kExact) {
        const float p0 = m0 * vx + m1 * vy + m2 * vz + m3;
        const float p1 = m4 * vx + m5 * vy + m6 * vz + m7;
        const float p2 = m8 * vx + m9 * vy + m10 * vz + m11;
        const float ai = ga[s], bi = gb[s];
        s1x += ai * p0, s1y += ai * p1, s1z += ai * p2, sa += ai;
        s2x += bi * p0, s2y += bi * p1, s2z += bi * p2, sb += bi;
      }
      if constexpr (M == NormalMethod::kEq3) {
        const int i = 9 * static_cast<int>(joint[s]);
        q00 += w * bone_normals[i], q01 += w * bone_normals[i + 1];
        q02 += w * bone_normals[i + 2], q10 += w * bone_normals[i + 3];
        q11 += w * bone_normals[i + 4], q12 += w * bone_normals[i + 5];
        q20 += w * bone_normals[i + 6], q21 += w * bone_normals[i + 7];
        q22 += w * bone_normals[i + 8];
      }
    }
    const float px = a00 * vx + a01 * vy + a02 * vz + b0;
    const float py = a10 * vx + a11 * vy + a12 * vz + b1;
    const float pz = a20 * vx + a21 * vy + a22 * vz + b2;
    ox[v] = px, oy[v] = py, oz[v] = pz;
    if constexpr (M == NormalMethod::kRecomputed) continue;
    const float rx = nx[v], ry = ny[v], rz = nz[v];
    float n0, n1, n2, scale2;  // scale2: |n|^2 of a well-conditioned result, for the test
    if constexpr (M == NormalMethod::kExact) {
      // tangent_frame(n'), inlined so it vectorizes.
      const float sign = rz >= 0.0f ? 1.0f : -1.0f;
      const float fa = -1.0f / (sign + rz);
      const float fb = rx * ry * fa;
      const float t1x = 1.0f + sign * rx * rx * fa, t1y = sign * fb, t1z = -sign * rx;
      const float t2x = fb, t2y = sign + ry * ry * fa, t2z = -ry;
      // J t = A t + sum_i a_i (p_i - v).
      const float j1x = a00 * t1x + a01 * t1y + a02 * t1z + s1x - sa * px;
      const float j1y = a10 * t1x + a11 * t1y + a12 * t1z + s1y - sa * py;
      const float j1z = a20 * t1x + a21 * t1y + a22 * t1z + s1z - sa * pz;
      const float j2x = a00 * t2x + a01 * t2y + a02 * t2z + s2x - sb * px;
      const float j2y = a10 * t2x + a11 * t2y + a12 * t2z + s2y - sb * py;
      const float j2z = a20 * t2x + a21 * t2y + a22 * t2z + s2z - sb * pz;
      n0 = j1y * j2z - j1z * j2y;
      n1 = j1z * j2x - j1x * j2z;
      n2 = j1x * j2y - j1y * j2x;
      scale2 = (j1x * j1x + j1y * j1y + j1z * j1z) * (j2x * j2x + j2y * j2y + j2z * j2z);
    } else if constexpr (M == NormalMethod::kEq2) {
      // cof(A) n' = n'x (c1 x c2) + n'y (c2 x c0) + n'z (c0 x c1), c_j the columns of A:
      // equal to (A t1) x (A t2) for t1 x t2 = n', without the frame.
      n0 = rx * (a11 * a22 - a21 * a12) + ry * (a12 * a20 - a22 * a10) +
           rz * (a10 * a21 - a20 * a11);
      n1 = rx * (a21 * a02 - a01 * a22) + ry * (a22 * a00 - a02 * a20) +
           rz * (a20 * a01 - a00 * a21);
      n2 = rx * (a01 * a12 - a11 * a02) + ry * (a02 * a10 - a12 * a00) +
           rz * (a00 * a11 - a10 * a01);
      const float f2 = a00 * a00 + a01 * a01 + a02 * a02 + a10 * a10 + a11 * a11 + a12 * a12 +
                       a20 * a20 + a21 * a21 + a22 * a22;
      scale2 = f2 * f2;
    } else if constexpr (M == NormalMethod::kEq3) {
      n0 = q00 * rx + q10 * ry + q20 * rz;
      n1 = q01 * rx + q11 * ry + q21 * rz;
      n2 = q02 * rx + q12 * ry + q22 * rz;
      scale2 = q00 * q00 + q01 * q01 + q02 * q02 + q10 * q10 + q11 * q11 + q12 * q12 + q20 * q20 +
               q21 * q21 + q22 * q22;
    } else {  // kBlended
      n0 = a00 * rx + a01 * ry + a02 * rz;
      n1 = a10 * rx + a11 * ry + a12 * rz;
      n2 = a20 * rx + a21 * ry + a22 * rz;
      scale2 = a00 * a00 + a01 * a01 + a02 * a02 + a10 * a10 + a11 * a11 + a12 * a12 + a20 * a20 +
               a21 * a21 + a22 * a22;
    }
    const float len2 = n0 * n0 + n1 * n1 + n2 * n2;
    // `&`, not `&&`: no branch in the loop. False for NaN too.
    const bool ok = (len2 > kZeroNormalLength2) & (len2 > kDegenerateSine2 * scale2);
    const float inv = 1.0f / std::sqrt(std::max(len2, kZeroNormalLength2));  // no branch
    bad += ok ? 0 : 1;
    // Selects, not products, so that a NaN result is written as 0 too.
    onx[v] = ok ? n0 * inv : 0.0f, ony[v] = ok ? n1 * inv : 0.0f, onz[v] = ok ? n2 * inv : 0.0f;
  }
  return bad;
}

using KernelFn = std::size_t (*)(const KernelArgs&, std::size_t, std::size_t);

// One function per (K, method) with runtime dispatch: GCC compiles each for AVX-512, AVX2+FMA
// and baseline x86-64 and picks one at load time by the CPU's features.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SKINRAY_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SKINRAY_CLONES
#endif

// The largest of `count` joint indices. A value (not std::max's reference) accumulator so that
// the reduction stays in registers and vectorizes (vpmaxuw); Run() checks every index on each
// call, so this pass is part of the per-frame cost.
SKINRAY_CLONES uint16_t max_joint_index(const uint16_t* __restrict joint, std::size_t count) {
  uint16_t largest = 0;
  for (std::size_t i = 0; i < count; ++i) largest = joint[i] > largest ? joint[i] : largest;
  return largest;
}

#define SKINRAY_KERNEL(K, M, name)                                                 \
  SKINRAY_CLONES std::size_t skin_##name##_##K(const KernelArgs& a, std::size_t b, \
                                               std::size_t e) {                    \
    return skin_kernel<K, NormalMethod::M>(a, b, e);                               \
  }
#define SKINRAY_KERNELS(K)             \
  SKINRAY_KERNEL(K, kExact, exact)     \
  SKINRAY_KERNEL(K, kEq2, eq2)         \
  SKINRAY_KERNEL(K, kEq3, eq3)         \
  SKINRAY_KERNEL(K, kBlended, blended) \
  SKINRAY_KERNEL(K, kRecomputed, positions)

SKINRAY_KERNELS(1)
SKINRAY_KERNELS(2)
SKINRAY_KERNELS(3)
SKINRAY_KERNELS(4)
SKINRAY_KERNELS(5)
SKINRAY_KERNELS(6)
SKINRAY_KERNELS(7)
SKINRAY_KERNELS(8)

#define SKINRAY_ROW(K) \
  { skin_exact_##K, skin_eq2_##K, skin_eq3_##K, skin_blended_##K, skin_positions_##K }
// Indexed [K - 1][method_index].
const KernelFn kKernels[kMaxInfluences][kMethodCount] = {
    SKINRAY_ROW(1), SKINRAY_ROW(2), SKINRAY_ROW(3), SKINRAY_ROW(4),
    SKINRAY_ROW(5), SKINRAY_ROW(6), SKINRAY_ROW(7), SKINRAY_ROW(8)};

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SKINRAY_HAVE_AVX512_PATH 1
// GCC 12's AVX-512 intrinsic headers trip -Wmaybe-uninitialized (their _mm512_undefined_*).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// The AVX-512 path: 16 vertices per step, and bone matrices looked up from per-frame
// struct-of-arrays tables instead of gathers, which are microcoded and slow on current Intel
// cores: vpermt2ps picks 16 entries of a 32-bone half table (two registers) in one uop.
// Palettes of up to 64 bones; larger ones use the portable loop above. Same arithmetic as
// skin_kernel.
constexpr int kTableBones = 64;
constexpr int kMatrixElements = 12;  // the 3x4 bone matrix, row-major
constexpr int kNormalElements = 9;   // eq3: Mbar^{-T}, column-major

struct BoneTables {
  // Element e of bone j: e[e][j]; elements 12..20 are eq3's normal matrices.
  alignas(64) float e[kMatrixElements + kNormalElements][kTableBones];
};

#define SKINRAY_AVX512 __attribute__((target("arch=x86-64-v4")))

// Row `r` (elements 4r..4r+3) of the 3x4 bone matrices, or eq3's column `r - 3` (elements
// 3r + 3..3r + 5) when `Elements` is 3, of the 16 bone indices in `idx`. `table` points to
// element 0's table row; when !Mixed it is offset to the 32-bone half that holds every index,
// and vpermt2ps (which uses the low 5 index bits) picks the 16 entries in one uop. Mixed: both
// halves and a blend by index bit 5 (`high`). A 64-bone palette needs 8 registers per element,
// so the tables are read from L1, not held in registers.
template <bool Mixed, int Elements = 4>
SKINRAY_AVX512 inline void lookup_row(const float* table, int r, __m512i idx, __mmask16 high,
                                      __m512 (&m)[Elements]) {
  const int first = Elements == 4 ? 4 * r : 3 * r + 3;
#pragma GCC unroll 4
  for (int c = 0; c < Elements; ++c) {
    const float* row = table + (first + c) * kTableBones;
    m[c] = _mm512_permutex2var_ps(_mm512_load_ps(row), idx, _mm512_load_ps(row + 16));
    if constexpr (Mixed) {
      const __m512 hi =
          _mm512_permutex2var_ps(_mm512_load_ps(row + 32), idx, _mm512_load_ps(row + 48));
      m[c] = _mm512_mask_blend_ps(high, m[c], hi);
    }
  }
}

// 1/x and 1/sqrt(x) from the 14-bit estimates plus one Newton step (~1e-7 relative, far
// below the 1e-4 rad the methods are tested to), instead of the slow full-precision divide.
SKINRAY_AVX512 inline __m512 reciprocal(__m512 x) {
  const __m512 y = _mm512_rcp14_ps(x);
  return y * (_mm512_set1_ps(2.0f) - x * y);
}
SKINRAY_AVX512 inline __m512 reciprocal_sqrt(__m512 x) {
  const __m512 y = _mm512_rsqrt14_ps(x);
  return y * (_mm512_set1_ps(1.5f) - _mm512_set1_ps(0.5f) * x * y * y);
}

// Loads and stores of one group of 16 vertices; `Masked`: only the `lanes` of a partial group
// at either end of a range (masked-off lanes are not touched in memory). `stream`: streaming
// stores, which need 64-byte aligned addresses.
template <bool Masked>
SKINRAY_AVX512 inline __m512 load(__mmask16 lanes, const float* p) {
  if constexpr (Masked) return _mm512_maskz_loadu_ps(lanes, p);
  return _mm512_loadu_ps(p);
}
template <bool Masked>
SKINRAY_AVX512 inline __m256i load_joints(__mmask16 lanes, const uint16_t* p) {
  if constexpr (Masked) return _mm256_maskz_loadu_epi16(lanes, p);
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
template <bool Masked>
SKINRAY_AVX512 inline void store(__mmask16 lanes, bool stream, float* p, __m512 value) {
  if constexpr (Masked)
    _mm512_mask_storeu_ps(p, lanes, value);
  else if (stream)
    _mm512_stream_ps(p, value);
  else
    _mm512_storeu_ps(p, value);
}

// Vertices [v, v + 16) (only `lanes` of them when Masked), with the slots' bone indices
// `idx` and table rows `table` (see lookup_row); returns how many got a zero-length normal.
template <int K, NormalMethod M, bool Mixed, bool Masked>
[[gnu::always_inline]] SKINRAY_AVX512 inline int skin_group_body(
    const KernelArgs& args, std::size_t v, __mmask16 lanes, bool stream, const __m512i (&idx)[K],
    const __mmask16 (&high)[K], const float* const (&table)[K]) {
  const float* __restrict x = args.x;
  const float* __restrict y = args.y;
  const float* __restrict z = args.z;
  const float* __restrict nx = args.nx;
  const float* __restrict ny = args.ny;
  const float* __restrict nz = args.nz;
  const float* __restrict weight = args.weight;
  const float* __restrict ga = args.ga;
  const float* __restrict gb = args.gb;
  float* __restrict ox = args.ox;
  float* __restrict oy = args.oy;
  float* __restrict oz = args.oz;
  float* __restrict onx = args.onx;
  float* __restrict ony = args.ony;
  float* __restrict onz = args.onz;
  const std::size_t stride = args.stride;
  const __m512 zero = _mm512_setzero_ps();
  const __m512 vx = load<Masked>(lanes, x + v), vy = load<Masked>(lanes, y + v),
               vz = load<Masked>(lanes, z + v);
  __m512 a00 = zero, a01 = zero, a02 = zero, a10 = zero, a11 = zero, a12 = zero, a20 = zero,
         a21 = zero, a22 = zero, b0 = zero, b1 = zero, b2 = zero;
  __m512 s1x = zero, s1y = zero, s1z = zero, s2x = zero, s2y = zero, s2z = zero, sa = zero,
         sb = zero;
  __m512 q00 = zero, q01 = zero, q02 = zero, q10 = zero, q11 = zero, q12 = zero, q20 = zero,
         q21 = zero, q22 = zero;
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k) {
    const std::size_t s = k * stride + v;
    const __m512 w = load<Masked>(lanes, weight + s);
    __m512 ai = zero, bi = zero;
    if constexpr (M == NormalMethod::kExact) {
      ai = load<Masked>(lanes, ga + s), bi = load<Masked>(lanes, gb + s);
      sa += ai, sb += bi;
    }
    // Row by row, so that only one row of the bone matrix is live at a time (exact needs
    // about 30 registers).
    __m512 m[4];
    lookup_row<Mixed>(table[k], 0, idx[k], high[k], m);
    a00 += w * m[0], a01 += w * m[1], a02 += w * m[2], b0 += w * m[3];
    if constexpr (M == NormalMethod::kExact) {
      const __m512 p = m[0] * vx + m[1] * vy + m[2] * vz + m[3];
      s1x += ai * p, s2x += bi * p;
    }
    lookup_row<Mixed>(table[k], 1, idx[k], high[k], m);
    a10 += w * m[0], a11 += w * m[1], a12 += w * m[2], b1 += w * m[3];
    if constexpr (M == NormalMethod::kExact) {
      const __m512 p = m[0] * vx + m[1] * vy + m[2] * vz + m[3];
      s1y += ai * p, s2y += bi * p;
    }
    lookup_row<Mixed>(table[k], 2, idx[k], high[k], m);
    a20 += w * m[0], a21 += w * m[1], a22 += w * m[2], b2 += w * m[3];
    if constexpr (M == NormalMethod::kExact) {
      const __m512 p = m[0] * vx + m[1] * vy + m[2] * vz + m[3];
      s1z += ai * p, s2z += bi * p;
    }
    if constexpr (M == NormalMethod::kEq3) {
      __m512 q[3];
      lookup_row<Mixed, 3>(table[k], 3, idx[k], high[k], q);
      q00 += w * q[0], q01 += w * q[1], q02 += w * q[2];
      lookup_row<Mixed, 3>(table[k], 4, idx[k], high[k], q);
      q10 += w * q[0], q11 += w * q[1], q12 += w * q[2];
      lookup_row<Mixed, 3>(table[k], 5, idx[k], high[k], q);
      q20 += w * q[0], q21 += w * q[1], q22 += w * q[2];
    }
  }
  const __m512 px = a00 * vx + a01 * vy + a02 * vz + b0;
  const __m512 py = a10 * vx + a11 * vy + a12 * vz + b1;
  const __m512 pz = a20 * vx + a21 * vy + a22 * vz + b2;
  store<Masked>(lanes, stream, ox + v, px);
  store<Masked>(lanes, stream, oy + v, py);
  store<Masked>(lanes, stream, oz + v, pz);
  if constexpr (M == NormalMethod::kRecomputed) {
    return 0;
  } else {
    const __m512 rx = load<Masked>(lanes, nx + v), ry = load<Masked>(lanes, ny + v),
                 rz = load<Masked>(lanes, nz + v);
    __m512 n0, n1, n2, scale2;
    if constexpr (M == NormalMethod::kExact) {
      const __m512 one = _mm512_set1_ps(1.0f);
      const __m512 sign = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(rz, zero, _CMP_GE_OQ), -one, one);
      const __m512 fa = -reciprocal(sign + rz);
      const __m512 fb = rx * ry * fa;
      const __m512 t1x = one + sign * rx * rx * fa, t1y = sign * fb, t1z = -sign * rx;
      const __m512 t2x = fb, t2y = sign + ry * ry * fa, t2z = -ry;
      const __m512 j1x = a00 * t1x + a01 * t1y + a02 * t1z + s1x - sa * px;
      const __m512 j1y = a10 * t1x + a11 * t1y + a12 * t1z + s1y - sa * py;
      const __m512 j1z = a20 * t1x + a21 * t1y + a22 * t1z + s1z - sa * pz;
      const __m512 j2x = a00 * t2x + a01 * t2y + a02 * t2z + s2x - sb * px;
      const __m512 j2y = a10 * t2x + a11 * t2y + a12 * t2z + s2y - sb * py;
      const __m512 j2z = a20 * t2x + a21 * t2y + a22 * t2z + s2z - sb * pz;
      n0 = j1y * j2z - j1z * j2y;
      n1 = j1z * j2x - j1x * j2z;
      n2 = j1x * j2y - j1y * j2x;
      scale2 = (j1x * j1x + j1y * j1y + j1z * j1z) * (j2x * j2x + j2y * j2y + j2z * j2z);
    } else if constexpr (M == NormalMethod::kEq2) {
      n0 = rx * (a11 * a22 - a21 * a12) + ry * (a12 * a20 - a22 * a10) +
           rz * (a10 * a21 - a20 * a11);
      n1 = rx * (a21 * a02 - a01 * a22) + ry * (a22 * a00 - a02 * a20) +
           rz * (a20 * a01 - a00 * a21);
      n2 = rx * (a01 * a12 - a11 * a02) + ry * (a02 * a10 - a12 * a00) +
           rz * (a00 * a11 - a10 * a01);
      const __m512 f2 = a00 * a00 + a01 * a01 + a02 * a02 + a10 * a10 + a11 * a11 + a12 * a12 +
                        a20 * a20 + a21 * a21 + a22 * a22;
      scale2 = f2 * f2;
    } else if constexpr (M == NormalMethod::kEq3) {
      n0 = q00 * rx + q10 * ry + q20 * rz;
      n1 = q01 * rx + q11 * ry + q21 * rz;
      n2 = q02 * rx + q12 * ry + q22 * rz;
      scale2 = q00 * q00 + q01 * q01 + q02 * q02 + q10 * q10 + q11 * q11 + q12 * q12 + q20 * q20 +
               q21 * q21 + q22 * q22;
    } else {
      n0 = a00 * rx + a01 * ry + a02 * rz;
      n1 = a10 * rx + a11 * ry + a12 * rz;
      n2 = a20 * rx + a21 * ry + a22 * rz;
      scale2 = a00 * a00 + a01 * a01 + a02 * a02 + a10 * a10 + a11 * a11 + a12 * a12 + a20 * a20 +
               a21 * a21 + a22 * a22;
    }
    const __m512 len2 = n0 * n0 + n1 * n1 + n2 * n2;
    const __mmask16 ok =
        _mm512_cmp_ps_mask(len2, _mm512_set1_ps(kZeroNormalLength2), _CMP_GT_OQ) &
        _mm512_cmp_ps_mask(len2, _mm512_set1_ps(kDegenerateSine2) * scale2, _CMP_GT_OQ);
    const __m512 inv = reciprocal_sqrt(_mm512_max_ps(len2, _mm512_set1_ps(kZeroNormalLength2)));
    store<Masked>(lanes, stream, onx + v, _mm512_maskz_mov_ps(ok, n0 * inv));
    store<Masked>(lanes, stream, ony + v, _mm512_maskz_mov_ps(ok, n1 * inv));
    store<Masked>(lanes, stream, onz + v, _mm512_maskz_mov_ps(ok, n2 * inv));
    return __builtin_popcount(static_cast<unsigned>(lanes & ~ok));
  }
}

// Loads the group's bone indices and takes the one-half lookups when every slot's 16 indices
// lie in one half of the table (always for <= 32 bones; most groups of a real mesh, whose
// neighbouring vertices share bones), else the blended lookups.
template <int K, NormalMethod M, bool Masked>
[[gnu::always_inline]] SKINRAY_AVX512 inline int skin_group(const KernelArgs& args,
                                                            const BoneTables& t, std::size_t v,
                                                            __mmask16 lanes, bool stream) {
  __m512i idx[K];
  __mmask16 high[K];
  const float* table[K];
  bool mixed = false;
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k) {
    idx[k] = _mm512_cvtepu16_epi32(load_joints<Masked>(lanes, args.joint + k * args.stride + v));
    high[k] = _mm512_test_epi32_mask(idx[k], _mm512_set1_epi32(kTableBones / 2));
    mixed |= high[k] != 0 && high[k] != lanes;
    table[k] = t.e[0] + (high[k] != 0 ? kTableBones / 2 : 0);
  }
  if (mixed) {
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k) table[k] = t.e[0];
    return skin_group_body<K, M, true, Masked>(args, v, lanes, stream, idx, high, table);
  }
  return skin_group_body<K, M, false, Masked>(args, v, lanes, stream, idx, high, table);
}

inline bool aligned64(const float* p) {
  return (reinterpret_cast<std::uintptr_t>(p) & 63) == 0;
}

template <int K, NormalMethod M>
SKINRAY_AVX512 std::size_t skin_avx512(const KernelArgs& args, const BoneTables& t,
                                       std::size_t begin, std::size_t end) {
  const KernelArgs a = args;  // a local copy: the pointers stay in registers across stores
  const auto first_lanes = [](std::size_t count) {  // count < 16
    return static_cast<__mmask16>((1u << count) - 1u);
  };
  std::size_t bad = 0, v = begin;
  bool stream = false;
  if (a.stream && v < end) {
    // A partial group up to the first 64-byte aligned output vertex; outputs allocated alike
    // share that offset, else the stores stay plain.
    const std::size_t head =
        std::min(end - v, ((0 - reinterpret_cast<std::uintptr_t>(a.ox + v)) & 63) / sizeof(float));
    if (head > 0) bad += skin_group<K, M, true>(a, t, v, first_lanes(head), false);
    v += head;
    stream = aligned64(a.ox + v) && aligned64(a.oy + v) && aligned64(a.oz + v) &&
             (M == NormalMethod::kRecomputed ||
              (aligned64(a.onx + v) && aligned64(a.ony + v) && aligned64(a.onz + v)));
  }
  for (; v + 16 <= end; v += 16) bad += skin_group<K, M, false>(a, t, v, 0xffff, stream);
  if (v < end) bad += skin_group<K, M, true>(a, t, v, first_lanes(end - v), false);
  if (stream) _mm_sfence();  // streaming stores are weakly ordered
  return bad;
}

using Avx512Fn = std::size_t (*)(const KernelArgs&, const BoneTables&, std::size_t, std::size_t);

constexpr Avx512Fn avx512_kernel(int k, NormalMethod m) {
  constexpr auto row = []<int K>(std::integral_constant<int, K>) {
    return std::array<Avx512Fn, kMethodCount>{
        skin_avx512<K, NormalMethod::kExact>, skin_avx512<K, NormalMethod::kEq2>,
        skin_avx512<K, NormalMethod::kEq3>, skin_avx512<K, NormalMethod::kBlended>,
        skin_avx512<K, NormalMethod::kRecomputed>};
  };
  constexpr std::array<std::array<Avx512Fn, kMethodCount>, kMaxInfluences> table = {
      row(std::integral_constant<int, 1>{}), row(std::integral_constant<int, 2>{}),
      row(std::integral_constant<int, 3>{}), row(std::integral_constant<int, 4>{}),
      row(std::integral_constant<int, 5>{}), row(std::integral_constant<int, 6>{}),
      row(std::integral_constant<int, 7>{}), row(std::integral_constant<int, 8>{})};
  return table[k - 1][method_index(m)];
}

bool cpu_has_avx512() {
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512cd");
  return has;
}
#pragma GCC diagnostic pop
#endif

// From this many vertices on, the AVX-512 path writes its outputs with streaming stores: the
// 24 bytes per vertex then no longer fit the core's L2 cache, and a plain store would first
// read each line from memory (an extra 24 bytes of traffic per vertex in a loop that is close
// to memory-bound at this size).
constexpr std::size_t kStreamVertices = std::size_t{1} << 18;

double frobenius2(const glm::dmat3& m) {
  return glm::dot(m[0], m[0]) + glm::dot(m[1], m[1]) + glm::dot(m[2], m[2]);
}

// Double-precision normal of one vertex by `method` (no fallback), for the rare vertices
// whose fast result was degenerate; `scale2` as in the kernel.
glm::dvec3 vertex_normal(const KernelArgs& args, int k_count, std::size_t v, NormalMethod method,
                         double* scale2) {
  glm::dmat3 a(0.0), q(0.0);  // column-major
  glm::dvec3 b(0.0), s1(0.0), s2(0.0);
  double sa = 0, sb = 0;
  const glm::dvec3 rest(args.x[v], args.y[v], args.z[v]);
  const glm::dvec3 n_rest(args.nx[v], args.ny[v], args.nz[v]);
  for (int k = 0; k < k_count; ++k) {
    const std::size_t s = k * args.stride + v;
    const double w = args.weight[s];
    const float* m = args.bones + 12 * static_cast<std::size_t>(args.joint[s]);
    glm::dmat3 mbar;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) mbar[c][r] = m[4 * r + c];
    const glm::dvec3 t(m[3], m[7], m[11]);
    a += w * mbar;
    b += w * t;
    if (method == NormalMethod::kExact) {
      const glm::dvec3 p = mbar * rest + t;
      s1 += static_cast<double>(args.ga[s]) * p, sa += args.ga[s];
      s2 += static_cast<double>(args.gb[s]) * p, sb += args.gb[s];
    }
    if (method == NormalMethod::kEq3) {
      const float* qi = args.bone_normals + 9 * static_cast<std::size_t>(args.joint[s]);
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) q[c][r] += w * qi[3 * c + r];
    }
  }
  const glm::dvec3 pos = a * rest + b;
  const TangentFrame frame = tangent_frame(glm::vec3(n_rest));
  const glm::dvec3 t1(frame.t1), t2(frame.t2);
  switch (method) {
    case NormalMethod::kExact: {
      const glm::dvec3 j1 = a * t1 + s1 - sa * pos, j2 = a * t2 + s2 - sb * pos;
      *scale2 = glm::dot(j1, j1) * glm::dot(j2, j2);
      return glm::cross(j1, j2);
    }
    case NormalMethod::kEq2:
      *scale2 = frobenius2(a) * frobenius2(a);
      return glm::cross(a * t1, a * t2);
    case NormalMethod::kEq3:
      *scale2 = frobenius2(q);
      return q * n_rest;
    case NormalMethod::kBlended:
      *scale2 = frobenius2(a);
      return a * n_rest;
    case NormalMethod::kRecomputed:
      break;
  }
  *scale2 = 0.0;
  return glm::dvec3(0.0);
}

// The documented fallback chain for vertices the kernel left at (0, 0, 0).
void fix_zero_normals(const KernelArgs& args, int k_count, NormalMethod method, std::size_t begin,
                      std::size_t end) {
  for (std::size_t v = begin; v < end; ++v) {
    if (args.onx[v] != 0.0f || args.ony[v] != 0.0f || args.onz[v] != 0.0f) continue;
    NormalMethod chain[3];
    int length = 0;
    if (method == NormalMethod::kExact || method == NormalMethod::kEq3)
      chain[length++] = NormalMethod::kEq2;
    if (method != NormalMethod::kBlended) chain[length++] = NormalMethod::kBlended;
    glm::dvec3 n(args.nx[v], args.ny[v], args.nz[v]);  // last resort: the rest normal
    for (int i = 0; i < length; ++i) {
      double scale2 = 0.0;
      const glm::dvec3 candidate = vertex_normal(args, k_count, v, chain[i], &scale2);
      const double len2 = glm::dot(candidate, candidate);
      if (len2 > kZeroNormalLength2 && len2 > kDegenerateSine2 * scale2 && std::isfinite(len2)) {
        n = candidate;
        break;
      }
    }
    n = glm::normalize(n);
    args.onx[v] = static_cast<float>(n.x);
    args.ony[v] = static_cast<float>(n.y);
    args.onz[v] = static_cast<float>(n.z);
  }
}

bool finite_matrix(const float* m, int count) {
  for (int i = 0; i < count; ++i)
    if (!std::isfinite(m[i])) return false;
  return true;
}

}  // namespace

void SkinningJob::set_rest(const PreparedMesh& mesh) {
  vertex_count = mesh.vertex_count;
  influence_count = mesh.influence_count;
  rest_x = mesh.x, rest_y = mesh.y, rest_z = mesh.z;
  rest_nx = mesh.nx, rest_ny = mesh.ny, rest_nz = mesh.nz;
  joint = mesh.joint;
  weight = mesh.weight;
  grad_t1 = mesh.grad_t1;
  grad_t2 = mesh.grad_t2;
}

// Everything Validate() checks, with the joint indices only of vertices [begin, end), so that
// threads running ranges of one job do not each scan the whole mesh.
static bool validate_job(const SkinningJob& job, std::size_t begin, std::size_t end,
                         std::string* why) {
  const auto& [method, bones, bone_normals, vertex_count, influence_count, rest_x, rest_y, rest_z,
               rest_nx, rest_ny, rest_nz, joint, weight, grad_t1, grad_t2, out_x, out_y, out_z,
               out_nx, out_ny, out_nz] = job;
  auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  const std::size_t n = vertex_count;
  if (influence_count < 1 || influence_count > kMaxInfluences)
    return fail("influence_count " + std::to_string(influence_count) + " is outside 1..8");
  const std::size_t slots = n * static_cast<std::size_t>(influence_count);
  if (bones.empty()) return fail("no bones");
  if (rest_x.size() != n || rest_y.size() != n || rest_z.size() != n)
    return fail("rest positions are not vertex_count long");
  if (out_x.size() != n || out_y.size() != n || out_z.size() != n)
    return fail("output positions are not vertex_count long");
  if (joint.size() != slots || weight.size() != slots)
    return fail("joint/weight spans are not influence_count * vertex_count long");
  if (method != NormalMethod::kRecomputed) {
    if (rest_nx.size() != n || rest_ny.size() != n || rest_nz.size() != n)
      return fail("rest normals are not vertex_count long");
    if (out_nx.size() != n || out_ny.size() != n || out_nz.size() != n)
      return fail("output normals are not vertex_count long");
  }
  if (method == NormalMethod::kExact && (grad_t1.size() != slots || grad_t2.size() != slots))
    return fail("gradient spans are not influence_count * vertex_count long");
  if (method == NormalMethod::kEq3 && bone_normals.size() != bones.size())
    return fail("eq3 needs one bone normal matrix per bone");
  for (const BoneMatrix& m : bones)
    if (!finite_matrix(&m.row[0].x, 12)) return fail("a bone matrix is not finite");
  if (method == NormalMethod::kEq3)
    for (const BoneNormalMatrix& m : bone_normals)
      if (!finite_matrix(&m.inverse_transpose[0].x, 9))
        return fail("a bone normal matrix is not finite");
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
  const bool normals = method != NormalMethod::kRecomputed;
  const KernelArgs args{
      &bones.data()->row[0].x,
      bone_normals.empty() ? nullptr : &bone_normals.data()->inverse_transpose[0].x,
      rest_x.data(),
      rest_y.data(),
      rest_z.data(),
      normals ? rest_nx.data() : nullptr,
      normals ? rest_ny.data() : nullptr,
      normals ? rest_nz.data() : nullptr,
      joint.data(),
      weight.data(),
      method == NormalMethod::kExact ? grad_t1.data() : nullptr,
      method == NormalMethod::kExact ? grad_t2.data() : nullptr,
      out_x.data(),
      out_y.data(),
      out_z.data(),
      normals ? out_nx.data() : nullptr,
      normals ? out_ny.data() : nullptr,
      normals ? out_nz.data() : nullptr,
      vertex_count,
      vertex_count >= kStreamVertices};
  std::size_t bad = 0;
#ifdef SKINRAY_HAVE_AVX512_PATH
  if (bones.size() <= static_cast<std::size_t>(kTableBones) && cpu_has_avx512()) {
    BoneTables tables{};
    for (std::size_t j = 0; j < bones.size(); ++j) {
      for (int e = 0; e < kMatrixElements; ++e) tables.e[e][j] = bones[j].row[e / 4][e % 4];
      if (method == NormalMethod::kEq3)
        for (int e = 0; e < kNormalElements; ++e)
          tables.e[kMatrixElements + e][j] = bone_normals[j].inverse_transpose[e / 3][e % 3];
    }
    bad = avx512_kernel(influence_count, method)(args, tables, begin, end);
  } else {
    bad = kKernels[influence_count - 1][method_index(method)](args, begin, end);
  }
#else
  bad = kKernels[influence_count - 1][method_index(method)](args, begin, end);
#endif
  if (bad > 0) fix_zero_normals(args, influence_count, method, begin, end);
  if (counters) counters->fallback_vertices += bad;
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
