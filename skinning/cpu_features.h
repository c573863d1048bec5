// The skinning kernels (which loop runs SkinningJob), which ones this CPU can execute, and
// which one kAuto picks.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace skinray {

enum class SkinningKernel {
  kAuto,      // the fastest the CPU and the palette allow (auto_kernel)
  kAvx512,    // the explicit AVX-512 kernel: bone tables, palettes of <= kAvx512MaxBones
  kAvx2,      // the portable loop built for x86-64-v3 (AVX2, FMA)
  kBaseline,  // the portable loop built for baseline x86-64 (SSE2)
};

inline constexpr int kKernelCount = 4;
inline constexpr std::array<SkinningKernel, kKernelCount> kAllKernels = {
    SkinningKernel::kAuto, SkinningKernel::kAvx512, SkinningKernel::kAvx2,
    SkinningKernel::kBaseline};

// The explicit AVX-512 kernel holds the palette in per-frame register tables of this many bones.
inline constexpr std::size_t kAvx512MaxBones = 64;

// "auto", "avx512", "avx2", "baseline".
std::string_view kernel_name(SkinningKernel kernel);
std::optional<SkinningKernel> parse_kernel(std::string_view name);

// Whether this CPU can execute `kernel` (from cpuid; kAuto: always).
bool cpu_supports(SkinningKernel kernel);

// What kAuto runs for a palette of `bone_count` bones: the AVX-512 kernel where the CPU has it
// and the palette fits its tables, else the portable loop for the best instruction set it is
// built for (AVX2, else baseline). There is no portable AVX-512 build: its gathers made it
// slower than the AVX2 loop (27.1 against 20.1 ms for exact, 1M vertices, 64 bones, AMD EPYC),
// and it took half of the library's compile time.
SkinningKernel auto_kernel(std::size_t bone_count);

// The kernel named by the environment variable SKINRAY_KERNEL (kAuto when unset or empty);
// nullopt for an unknown name. For a caller (a command, a benchmark) to read once and put in
// SkinningJob::kernel; the skinning loop itself never reads the environment.
std::optional<SkinningKernel> kernel_from_env();

}  // namespace skinray
