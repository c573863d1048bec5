// The portable loop (skinning_kernel.h) for one target, one skinning model and one side of
// kSplitK (kernels.h): the build compiles this file once for each (skinning/CMakeLists.txt sets
// SKINRAY_PORTABLE_LEVEL to the x86-64 level, 3 for x86-64-v3 (AVX2 + FMA) or 1 for baseline
// x86-64, SKINRAY_KERNEL_MODEL to kLinearBlend or kDualQuaternion, and
// SKINRAY_KERNEL_UPPER_K to 0 for K <= kSplitK or 1 for K > kSplitK). Each is a separately named
// function, so that a job can ask for any of them (GCC's target_clones would pick one at load
// time).
#include "skinning/kernel/skinning_kernel.h"

#if !defined(SKINRAY_PORTABLE_LEVEL) || !defined(SKINRAY_KERNEL_MODEL) || \
    !defined(SKINRAY_KERNEL_UPPER_K)
#error "built by skinning/CMakeLists.txt, which defines the target, the model and the K range"
#endif

namespace skinray::kernel {
namespace {

#if SKINRAY_PORTABLE_LEVEL == 3
constexpr PortableTarget kTarget = PortableTarget::kAvx2;
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SKINRAY_TARGET [[gnu::target("arch=x86-64-v3")]]
#else
#define SKINRAY_TARGET  // elsewhere cpu_supports(kAvx2) is false
#endif
#else
constexpr PortableTarget kTarget = PortableTarget::kBaseline;
#define SKINRAY_TARGET
#endif
constexpr SkinningModel kSkinning = SkinningModel::SKINRAY_KERNEL_MODEL;
constexpr bool kUpperK = SKINRAY_KERNEL_UPPER_K != 0;
constexpr int kFirstK = kUpperK ? kSplitK + 1 : 1, kLastK = kUpperK ? kMaxInfluences : kSplitK;

template <int K, class Model>
struct Portable {
  SKINRAY_TARGET static std::size_t run(const KernelArgs& a, std::size_t b, std::size_t e) {
    return portable_loop<K, Model>(a, b, e);
  }
};

// Only this model's kernels are instantiated here (a template, so that the other branch is not).
template <SkinningModel S>
constexpr auto model_table() {
  if constexpr (S == SkinningModel::kDualQuaternion)
    return kernel_table<Portable, DualQuaternionBlend, kFirstK, kLastK>();
  else
    return kernel_table<Portable, LinearBlend, kFirstK, kLastK>();
}
constexpr auto kTable = model_table<kSkinning>();

}  // namespace

// Defined here for this unit's target, model and K range alone, and instantiated for them; the
// dispatcher (kernel_dispatch.cpp) calls the instantiation of each unit.
template <PortableTarget Target, SkinningModel Skinning, bool UpperK>
std::size_t skin_portable_target(const KernelArgs& args, int k, std::size_t variant,
                                 std::size_t begin, std::size_t end) {
  static_assert(Target == kTarget && Skinning == kSkinning && UpperK == kUpperK);
  return kTable[k - 1][variant](args, begin, end);
}
template std::size_t skin_portable_target<kTarget, kSkinning, kUpperK>(const KernelArgs&, int,
                                                                       std::size_t, std::size_t,
                                                                       std::size_t);

}  // namespace skinray::kernel
