// The portable loop (skinning_kernel.h) built three times, for x86-64-v4 (AVX-512), x86-64-v3
// (AVX2 + FMA) and baseline x86-64, as separately named functions so that a job can ask for
// any of them (GCC's target_clones would pick one at load time).
#include "skinning/skinning_kernel.h"

namespace skinray::kernel {
namespace {

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SKINRAY_TARGET(arch) [[gnu::target(arch)]]
#else
#define SKINRAY_TARGET(arch)
#endif

// Name<K, Model>::run for one target.
#define SKINRAY_PORTABLE(Name, target)                                                 \
  template <int K, class Model>                                                        \
  struct Name {                                                                        \
    target static std::size_t run(const KernelArgs& a, std::size_t b, std::size_t e) { \
      return portable_loop<K, Model>(a, b, e);                                         \
    }                                                                                  \
  };
SKINRAY_PORTABLE(PortableV4, SKINRAY_TARGET("arch=x86-64-v4"))
SKINRAY_PORTABLE(PortableV3, SKINRAY_TARGET("arch=x86-64-v3"))
SKINRAY_PORTABLE(PortableBaseline, )

// Per model: [kernel][K - 1][variant].
template <template <NormalMethod, bool> class Model>
constexpr std::array kTables = {kernel_table<PortableV4, Model>(),
                                kernel_table<PortableV3, Model>(),
                                kernel_table<PortableBaseline, Model>()};

}  // namespace

std::size_t skin_portable(SkinningKernel kernel, SkinningModel skinning, const KernelArgs& args,
                          int k, NormalMethod method, std::size_t begin, std::size_t end) {
  const int target = kernel == SkinningKernel::kPortableAvx512 ? 0
                     : kernel == SkinningKernel::kAvx2         ? 1
                                                               : 2;
  const std::size_t variant =
      variant_index(method, args.implied_last_gradient,
                    args.otx != nullptr && kernel_has_tangents(skinning, method));
  const auto run = skinning == SkinningModel::kDualQuaternion
                       ? kTables<DualQuaternionBlend>[target][k - 1][variant]
                       : kTables<LinearBlend>[target][k - 1][variant];
  return run(args, begin, end);
}

}  // namespace skinray::kernel
