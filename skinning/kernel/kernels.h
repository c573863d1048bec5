// The skinning kernels as the job calls them: which variant of a model family runs, and the
// entry points of the per-target kernels. Each (target, skinning model) pair is a translation
// unit of its own, built from one source (portable_kernels.cpp, avx512_kernels.cpp; see
// skinning/CMakeLists.txt), so that a build compiles them side by side. Internal to skinning/.
#pragma once

#include <cstddef>

#include "skinning/cpu_features.h"
#include "skinning/kernel/kernel_lanes.h"
#include "skinning/normal_methods.h"

namespace skinray::kernel {

// What a kernel run writes: positions and the method's normals; positions only (the skinning
// job with no normal outputs); or normals only (a frame's methods after the first, whose
// positions an earlier run wrote).
enum class KernelOutputs { kPositionsAndNormals, kPositionsOnly, kNormalsOnly };

// The methods with a normals-only kernel: every method of the loop a frame may pose after
// another. Exact, the first when asked for (posing.h), writes the positions it skins.
constexpr bool kernel_has_normals_only(NormalMethod method) {
  return method != NormalMethod::kExact &&
         method_facts(method).source == NormalSource::kSkinningLoop;
}

// The kernel variants of a model family, in table order: one per normal method (the slot of
// kRecomputed, whose normals come from the posed mesh, is the positions-only kernel), exact with
// the last slot's gradient implied, exact with tangents (WithTangents) without and with the
// implied slot, then each method's normals-only kernel (NormalsOnly; kernel_has_normals_only).
inline constexpr std::size_t kWithPositionsVariants = kMethodCount + 3;
inline constexpr std::size_t kVariantCount = kWithPositionsVariants + kMethodCount;
inline constexpr NormalMethod kPositionsOnlySlot = NormalMethod::kRecomputed;
constexpr std::size_t variant_index(NormalMethod method, bool implied_last_gradient,
                                    bool tangents = false,
                                    KernelOutputs outputs = KernelOutputs::kPositionsAndNormals) {
  if (outputs == KernelOutputs::kPositionsOnly)
    return static_cast<std::size_t>(method_index(kPositionsOnlySlot));
  if (outputs == KernelOutputs::kNormalsOnly)
    return kWithPositionsVariants + static_cast<std::size_t>(method_index(method));
  if (method == NormalMethod::kExact && tangents)
    return static_cast<std::size_t>(kMethodCount) + (implied_last_gradient ? 2 : 1);
  return method == NormalMethod::kExact && implied_last_gradient
             ? static_cast<std::size_t>(kMethodCount)
             : static_cast<std::size_t>(method_index(method));
}
// True where a tangent kernel exists (the table's entry is not null).
constexpr bool kernel_has_tangents(SkinningModel skinning, NormalMethod method) {
  return skinning == SkinningModel::kLinearBlend && method == NormalMethod::kExact;
}

// The targets the portable loop is built for: x86-64-v3 (AVX2 + FMA) and baseline x86-64.
enum class PortableTarget { kAvx2, kBaseline };

// The portable loop's translation units also split the influence counts: K <= kSplitK and
// K > kSplitK (about the same compile time each, which grows with K).
inline constexpr int kSplitK = 6;

// One translation unit each: the portable loop of `Target` for skinning model `Skinning` and
// the influence counts on one side of kSplitK (`UpperK`), and the AVX-512 kernel for
// `Skinning`, with k influences and variant variant_index(). Return how many normals were left
// at (0, 0, 0). Each is defined and explicitly instantiated in its own unit only.
template <PortableTarget Target, SkinningModel Skinning, bool UpperK>
std::size_t skin_portable_target(const KernelArgs& args, int k, std::size_t variant,
                                 std::size_t begin, std::size_t end);
template <SkinningModel Skinning>
std::size_t skin_avx512_model(const KernelArgs& args, int k, std::size_t variant, std::size_t begin,
                              std::size_t end);

// The kernels for a vertex range (kernel_dispatch.cpp); return how many normals were left at
// (0, 0, 0). skin_portable: kAvx2 or kBaseline. skin_avx512: at most
// kAvx512MaxBones bones; only where cpu_supports(kAvx512).
std::size_t skin_portable(SkinningKernel kernel, SkinningModel skinning, const KernelArgs& args,
                          int k, NormalMethod method, std::size_t begin, std::size_t end);
std::size_t skin_avx512(SkinningModel skinning, const KernelArgs& args, int k, NormalMethod method,
                        std::size_t begin, std::size_t end);

}  // namespace skinray::kernel
