// The explicit AVX-512 kernel for one skinning model (the build compiles this file once per
// model, with SKINRAY_KERNEL_MODEL kLinearBlend or kDualQuaternion): 16 vertices per step, and bone
// matrices looked up from per-frame struct-of-arrays tables instead of gathers, which are
// microcoded and slow on current Intel cores: vpermt2ps picks 16 entries of a 32-bone half table
// (two registers) in one uop. Palettes of up to kAvx512MaxBones bones; larger ones use the portable
// loop. The arithmetic is skinning_kernel.h's, with __m512 lanes.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

// Everything the kernel headers include but their own templates, first, so that none of it is
// compiled for AVX-512 below (an inline function of it could be the copy the linker keeps).
#include "skinning/character.h"
#include "skinning/cpu_features.h"
#include "skinning/degenerate_normal.h"
#include "skinning/normal_methods.h"

#ifndef SKINRAY_KERNEL_MODEL
#error "built by skinning/CMakeLists.txt with SKINRAY_KERNEL_MODEL"
#endif

// The shared loop body (templates only) compiled for AVX-512 in this file, so that it inlines
// the AVX-512 operations below. Its instantiations here are on this file's internal types
// (Floats16, GroupIo), so none is shared with the other kernels' files.
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")
#include "skinning/kernel/skinning_kernel.h"
#pragma GCC pop_options

namespace skinray::kernel {
namespace {

// GCC 12's AVX-512 intrinsic headers trip -Wmaybe-uninitialized (their _mm512_undefined_*).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#define SKINRAY_AVX512 [[gnu::always_inline]] __attribute__((target("arch=x86-64-v4"))) inline

// The lane type: __m512 without its may_alias attribute, which a template argument would drop
// (-Wignored-attributes); the intrinsics take and return it as __m512.
typedef float Floats16 __attribute__((vector_size(64)));

constexpr int kTableBones = static_cast<int>(kAvx512MaxBones);
constexpr int kMatrixElements = 12;  // the 3x4 bone matrix, row-major
constexpr int kNormalElements = 9;   // eq3: Mbar^{-T}, column-major

struct BoneTables {
  // Element e of bone j: e[e][j]. Linear blend: the matrix, then (eq3) the normal matrix from
  // element 12; dual quaternion: BoneDualQuaternion's 17 elements.
  alignas(64) float e[kMatrixElements + kNormalElements][kTableBones];
};
static_assert(kDualQuaternionElements <= kMatrixElements + kNormalElements);

}  // namespace

template <>
struct Lane<Floats16> {
  using Mask = __mmask16;
  SKINRAY_AVX512 static Floats16 splat(float value) { return _mm512_set1_ps(value); }
  SKINRAY_AVX512 static Mask greater(Floats16 a, Floats16 b) {
    return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ);
  }
  SKINRAY_AVX512 static Mask nonnegative(Floats16 a) {
    return _mm512_cmp_ps_mask(a, _mm512_setzero_ps(), _CMP_GE_OQ);
  }
  SKINRAY_AVX512 static Mask both(Mask a, Mask b) { return a & b; }
  SKINRAY_AVX512 static Floats16 select(Mask m, Floats16 a, Floats16 b) {
    return _mm512_mask_blend_ps(m, b, a);
  }
  SKINRAY_AVX512 static Floats16 zero_unless(Mask m, Floats16 a) {
    return _mm512_maskz_mov_ps(m, a);
  }
  SKINRAY_AVX512 static Floats16 max(Floats16 a, Floats16 b) { return _mm512_max_ps(a, b); }
  // 1/x and 1/sqrt(x) from the 14-bit estimates plus one Newton step (~1e-7 relative, far
  // below the 1e-4 rad the methods are tested to), instead of the slow full-precision divide.
  SKINRAY_AVX512 static Floats16 reciprocal(Floats16 x) {
    const Floats16 y = _mm512_rcp14_ps(x);
    return y * (_mm512_set1_ps(2.0f) - x * y);
  }
  SKINRAY_AVX512 static Floats16 reciprocal_sqrt(Floats16 x) {
    const Floats16 y = _mm512_rsqrt14_ps(x);
    return y * (_mm512_set1_ps(1.5f) - _mm512_set1_ps(0.5f) * x * y * y);
  }
};

namespace {

// Table elements first..first + N - 1 (rows of the tables, e.g. row r of the 3x4 bone matrices
// at 4r) of the 16 bone indices in `idx`. `table` points to element 0's table row; when !Mixed
// it is offset to the 32-bone half that holds every index, and vpermt2ps (which uses the low 5
// index bits) picks the 16 entries in one uop. Mixed: both halves and a blend by index bit 5
// (`high`). A 64-bone palette needs 8 registers per element, so the tables are read from L1,
// not held in registers.
template <bool Mixed, int N>
SKINRAY_AVX512 void lookup_elements(const float* table, int first, __m512i idx, __mmask16 high,
                                    Floats16 (&m)[N]) {
#pragma GCC unroll 8
  for (int c = 0; c < N; ++c) {
    const float* row = table + (first + c) * kTableBones;
    m[c] = _mm512_permutex2var_ps(_mm512_load_ps(row), idx, _mm512_load_ps(row + 16));
    if constexpr (Mixed) {
      const Floats16 hi =
          _mm512_permutex2var_ps(_mm512_load_ps(row + 32), idx, _mm512_load_ps(row + 48));
      m[c] = _mm512_mask_blend_ps(high, m[c], hi);
    }
  }
}

// Memory access of one group of 16 vertices, with the slots' bone indices `idx` and table rows
// `table` (see lookup_elements). `Masked`: only the `lanes` of a partial group at either end of a
// range (masked-off lanes are not touched in memory). `stream`: streaming stores, which need
// 64-byte aligned addresses.
template <int K, bool Mixed, bool Masked>
struct GroupIo {
  using Lane = Floats16;
  const KernelArgs& args;
  __mmask16 lanes;
  bool stream;
  const __m512i (&idx)[K];
  const __mmask16 (&high)[K];
  const float* const (&table)[K];

  SKINRAY_AVX512 Floats16 load(const float* p, std::size_t i) const {
    if constexpr (Masked) return _mm512_maskz_loadu_ps(lanes, p + i);
    return _mm512_loadu_ps(p + i);
  }
  SKINRAY_AVX512 void store(float* p, std::size_t i, Floats16 value) const {
    if constexpr (Masked)
      _mm512_mask_storeu_ps(p + i, lanes, value);
    else if (stream)
      _mm512_stream_ps(p + i, value);
    else
      _mm512_storeu_ps(p + i, value);
  }
  SKINRAY_AVX512 __mmask16 all_lanes() const { return lanes; }
  SKINRAY_AVX512 void bone_row(int k, std::size_t, int r, Floats16 (&m)[4]) const {
    lookup_elements<Mixed>(table[k], 4 * r, idx[k], high[k], m);
  }
  SKINRAY_AVX512 void normal_column(int k, std::size_t, int c, Floats16 (&q)[3]) const {
    lookup_elements<Mixed>(table[k], kMatrixElements + 3 * c, idx[k], high[k], q);
  }
  // Dual quaternion skinning's tables hold BoneDualQuaternion's elements from row 0.
  template <int N>
  SKINRAY_AVX512 void dual_quaternion_elements(int k, std::size_t, int first,
                                               Floats16 (&q)[N]) const {
    lookup_elements<Mixed>(table[k], first, idx[k], high[k], q);
  }
};

template <bool Masked>
SKINRAY_AVX512 __m256i load_joints(__mmask16 lanes, const uint16_t* p) {
  if constexpr (Masked) return _mm256_maskz_loadu_epi16(lanes, p);
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// Vertices [v, v + 16) (only `lanes` of them when Masked); returns how many got a zero-length
// normal. Takes the one-half lookups when every slot's 16 indices lie in one half of the table
// (always for <= 32 bones; most groups of a real mesh, whose neighbouring vertices share
// bones), else the blended lookups.
template <int K, class Model, bool Masked>
SKINRAY_AVX512 int skin_group(const KernelArgs& args, const BoneTables& t, std::size_t v,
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
  __mmask16 ok;
  if (mixed) {
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k) table[k] = t.e[0];
    ok = skin_lanes<K, Model>(GroupIo<K, true, Masked>{args, lanes, stream, idx, high, table}, v);
  } else {
    ok = skin_lanes<K, Model>(GroupIo<K, false, Masked>{args, lanes, stream, idx, high, table}, v);
  }
  return __builtin_popcount(static_cast<unsigned>(lanes & ~ok));
}

bool aligned64(const float* p) {
  return (reinterpret_cast<std::uintptr_t>(p) & 63) == 0;
}

template <int K, class Model>
struct Avx512Kernel {
  __attribute__((target("arch=x86-64-v4"))) static std::size_t run(const KernelArgs& args,
                                                                   const BoneTables& t,
                                                                   std::size_t begin,
                                                                   std::size_t end) {
    const KernelArgs a = args;  // a local copy: the pointers stay in registers across stores
    const auto first_lanes = [](std::size_t count) {  // count < 16
      return static_cast<__mmask16>((1u << count) - 1u);
    };
    std::size_t bad = 0, v = begin;
    bool stream = false;
    if (a.stream && v < end) {
      // A partial group up to the first 64-byte aligned output vertex; outputs allocated
      // alike share that offset, else the stores stay plain.
      const float* first_output = kKernelPositions<Model> ? a.ox : a.onx;
      const std::size_t head = std::min(
          end - v, ((0 - reinterpret_cast<std::uintptr_t>(first_output + v)) & 63) / sizeof(float));
      if (head > 0) bad += skin_group<K, Model, true>(a, t, v, first_lanes(head), false);
      v += head;
      stream = (!kKernelPositions<Model> ||
                (aligned64(a.ox + v) && aligned64(a.oy + v) && aligned64(a.oz + v))) &&
               (!Model::kNormals ||
                (aligned64(a.onx + v) && aligned64(a.ony + v) && aligned64(a.onz + v))) &&
               (!kKernelTangents<Model> ||
                (aligned64(a.otx + v) && aligned64(a.oty + v) && aligned64(a.otz + v)));
    }
    for (; v + 16 <= end; v += 16) bad += skin_group<K, Model, false>(a, t, v, 0xffff, stream);
    if (v < end) bad += skin_group<K, Model, true>(a, t, v, first_lanes(end - v), false);
    if (stream) _mm_sfence();  // streaming stores are weakly ordered
    return bad;
  }
};

constexpr SkinningModel kSkinning = SkinningModel::SKINRAY_KERNEL_MODEL;

// Only this model's kernels are instantiated here (a template, so that the other branch is not).
template <SkinningModel S>
constexpr auto model_table() {
  if constexpr (S == SkinningModel::kDualQuaternion)
    return kernel_table<Avx512Kernel, DualQuaternionBlend>();
  else
    return kernel_table<Avx512Kernel, LinearBlend>();
}
constexpr auto kTable = model_table<kSkinning>();

#pragma GCC diagnostic pop

}  // namespace

// Defined here for this unit's model alone, and instantiated for it; the dispatcher
// (kernel_dispatch.cpp) calls the instantiation of each unit.
template <SkinningModel Skinning>
std::size_t skin_avx512_model(const KernelArgs& args, int k, std::size_t variant, std::size_t begin,
                              std::size_t end) {
  static_assert(Skinning == kSkinning);
  BoneTables tables{};
  if constexpr (kSkinning == SkinningModel::kDualQuaternion) {
    for (std::size_t j = 0; j < args.bone_count; ++j)
      for (int e = 0; e < kDualQuaternionElements; ++e)
        tables.e[e][j] = args.bone_dqs[kDualQuaternionElements * j + e];
  } else {
    for (std::size_t j = 0; j < args.bone_count; ++j) {
      for (int e = 0; e < kMatrixElements; ++e)
        tables.e[e][j] = args.bones[kMatrixElements * j + e];
      if (variant == variant_index(NormalMethod::kEq3, false) ||
          variant == variant_index(NormalMethod::kEq3, false, false, KernelOutputs::kNormalsOnly))
        for (int e = 0; e < kNormalElements; ++e)
          tables.e[kMatrixElements + e][j] = args.bone_normals[kNormalElements * j + e];
    }
  }
  return kTable[k - 1][variant](args, tables, begin, end);
}
template std::size_t skin_avx512_model<kSkinning>(const KernelArgs&, int, std::size_t, std::size_t,
                                                  std::size_t);

}  // namespace skinray::kernel

#else

#include "skinning/kernel/kernels.h"

namespace skinray::kernel {
// Not built for this compiler or architecture; cpu_supports(kAvx512) is false.
template <SkinningModel Skinning>
std::size_t skin_avx512_model(const KernelArgs&, int, std::size_t, std::size_t, std::size_t) {
  return 0;
}
template std::size_t skin_avx512_model<SkinningModel::SKINRAY_KERNEL_MODEL>(const KernelArgs&, int,
                                                                            std::size_t,
                                                                            std::size_t,
                                                                            std::size_t);
}  // namespace skinray::kernel

#endif
