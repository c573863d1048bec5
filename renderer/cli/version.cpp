#include "renderer/cli/version.h"

#include <cstddef>

#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/kernel_report.h"
#include "skinning/cpu_features.h"
#include "skinray_version.h"  // generated at build time (version.cmake)

namespace skinray::cli {

std::string version_line() {
  return std::string("skinray ") + SKINRAY_VERSION + " (git " + SKINRAY_COMMIT + ")";
}

std::string version_text() {
  // The kernels of a small palette and of one past the AVX-512 tables (kernel_report names each
  // distinct one).
  const std::size_t palettes[] = {1, kAvx512MaxBones + 1};
  const EmbreeDevice device;
  return version_line() + "\n" + "built with OpenImageIO " + SKINRAY_OIIO_VERSION +
         " (loaded only to write images)\n" + kernel_report(device, palettes) +
         " on this CPU (skinning: palettes up to " + std::to_string(kAvx512MaxBones) +
         " bones, then larger)";
}

}  // namespace skinray::cli
