// Which SIMD kernels a run uses (the skinning loop's, Embree's), for the run's log: frames
// rendered on machines whose kernels differ agree only within the golden tolerance, not bit for
// bit, so a render farm's logs should say which ran where.
#pragma once

#include <span>
#include <string>

#include "renderer/tracing/embree_device.h"

namespace skinray {

// Embree's instruction set on this CPU as its device reports it: "avx512" (native 16-wide
// packets), "avx2" or "avx" (8-wide; AVX2 where the CPU has it), else "sse".
std::string embree_isa(const EmbreeDevice& device);

// "kernels: skinning avx512, embree avx2 (Embree 3.13.5)": the skinning kernels kAuto picks for
// palettes of `palette_sizes` bones (each distinct one, "/"-separated), and Embree's.
std::string kernel_report(const EmbreeDevice& device, std::span<const std::size_t> palette_sizes);

}  // namespace skinray
