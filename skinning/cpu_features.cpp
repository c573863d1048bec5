#include "skinning/cpu_features.h"

#include <cstdlib>

namespace skinray {

std::string_view kernel_name(SkinningKernel kernel) {
  switch (kernel) {
    case SkinningKernel::kAuto:
      return "auto";
    case SkinningKernel::kAvx512:
      return "avx512";
    case SkinningKernel::kAvx2:
      return "avx2";
    case SkinningKernel::kBaseline:
      return "baseline";
  }
  return "?";
}

std::optional<SkinningKernel> parse_kernel(std::string_view name) {
  for (SkinningKernel kernel : kAllKernels)
    if (kernel_name(kernel) == name) return kernel;
  return std::nullopt;
}

bool cpu_supports(SkinningKernel kernel) {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  switch (kernel) {
    case SkinningKernel::kAuto:
    case SkinningKernel::kBaseline:
      return true;
    // The explicit kernel also uses AVX-512 BW/DQ/VL/CD, all part of x86-64-v4.
    case SkinningKernel::kAvx512:
      return __builtin_cpu_supports("x86-64-v4");
    case SkinningKernel::kAvx2:
      return __builtin_cpu_supports("x86-64-v3");
  }
  return false;
#else
  // Elsewhere only the portable loop, built for the compiler's default target.
  return kernel == SkinningKernel::kAuto || kernel == SkinningKernel::kBaseline;
#endif
}

SkinningKernel auto_kernel(std::size_t bone_count) {
  if (bone_count <= kAvx512MaxBones && cpu_supports(SkinningKernel::kAvx512))
    return SkinningKernel::kAvx512;
  return cpu_supports(SkinningKernel::kAvx2) ? SkinningKernel::kAvx2 : SkinningKernel::kBaseline;
}

std::optional<SkinningKernel> kernel_from_env() {
  const char* value = std::getenv("SKINRAY_KERNEL");
  if (value == nullptr || *value == '\0') return SkinningKernel::kAuto;
  return parse_kernel(value);
}

}  // namespace skinray
