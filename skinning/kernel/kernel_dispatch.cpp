// The job's entry to the kernels: the variant of a method, then the translation unit of the
// kernel and skinning model (kernels.h).
#include "skinning/kernel/kernels.h"

namespace skinray::kernel {

namespace {

std::size_t variant_of(SkinningModel skinning, const KernelArgs& args, NormalMethod method) {
  const KernelOutputs outputs = args.onx == nullptr  ? KernelOutputs::kPositionsOnly
                                : args.ox == nullptr ? KernelOutputs::kNormalsOnly
                                                     : KernelOutputs::kPositionsAndNormals;
  return variant_index(method, args.implied_last_gradient,
                       args.otx != nullptr && kernel_has_tangents(skinning, method), outputs);
}

template <PortableTarget Target, SkinningModel Skinning>
std::size_t portable(const KernelArgs& args, int k, std::size_t variant, std::size_t begin,
                     std::size_t end) {
  if (k > kSplitK)
    return skin_portable_target<Target, Skinning, true>(args, k, variant, begin, end);
  return skin_portable_target<Target, Skinning, false>(args, k, variant, begin, end);
}

template <PortableTarget Target>
std::size_t portable(SkinningModel skinning, const KernelArgs& args, int k, std::size_t variant,
                     std::size_t begin, std::size_t end) {
  if (skinning == SkinningModel::kDualQuaternion)
    return portable<Target, SkinningModel::kDualQuaternion>(args, k, variant, begin, end);
  return portable<Target, SkinningModel::kLinearBlend>(args, k, variant, begin, end);
}

}  // namespace

std::size_t skin_portable(SkinningKernel kernel, SkinningModel skinning, const KernelArgs& args,
                          int k, NormalMethod method, std::size_t begin, std::size_t end) {
  const std::size_t variant = variant_of(skinning, args, method);
  if (kernel == SkinningKernel::kAvx2)
    return portable<PortableTarget::kAvx2>(skinning, args, k, variant, begin, end);
  return portable<PortableTarget::kBaseline>(skinning, args, k, variant, begin, end);
}

std::size_t skin_avx512(SkinningModel skinning, const KernelArgs& args, int k, NormalMethod method,
                        std::size_t begin, std::size_t end) {
  const std::size_t variant = variant_of(skinning, args, method);
  if (skinning == SkinningModel::kDualQuaternion)
    return skin_avx512_model<SkinningModel::kDualQuaternion>(args, k, variant, begin, end);
  return skin_avx512_model<SkinningModel::kLinearBlend>(args, k, variant, begin, end);
}

}  // namespace skinray::kernel
