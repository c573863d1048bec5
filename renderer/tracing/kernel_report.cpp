#include "renderer/tracing/kernel_report.h"

#include <algorithm>
#include <vector>

#include "skinning/cpu_features.h"

namespace skinray {

std::string embree_isa(const EmbreeDevice& device) {
  // Embree answers these from the CPU it runs on (hasISA), not only from how it was built.
  if (rtcGetDeviceProperty(device.get(), RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED))
    return "avx512";
  if (rtcGetDeviceProperty(device.get(), RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED))
    return cpu_supports(SkinningKernel::kAvx2) ? "avx2" : "avx";
  return "sse";
}

std::string kernel_report(const EmbreeDevice& device, std::span<const std::size_t> palette_sizes) {
  std::vector<std::string> skinning;
  for (std::size_t bones : palette_sizes) {
    const std::string name(kernel_name(auto_kernel(bones)));
    if (std::find(skinning.begin(), skinning.end(), name) == skinning.end())
      skinning.push_back(name);
  }
  std::string text = "kernels: skinning ";
  for (std::size_t i = 0; i < skinning.size(); ++i) text += (i ? "/" : "") + skinning[i];
  if (skinning.empty()) text += "none";
  const long version = rtcGetDeviceProperty(device.get(), RTC_DEVICE_PROPERTY_VERSION);
  text += ", embree " + embree_isa(device) + " (Embree " + std::to_string(version / 10000) + "." +
          std::to_string(version / 100 % 100) + "." + std::to_string(version % 100) + ")";
  return text;
}

}  // namespace skinray
