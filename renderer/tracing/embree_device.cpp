#include "renderer/tracing/embree_device.h"

#include <stdexcept>
#include <string>

namespace skinray {

EmbreeDevice::EmbreeDevice() {
  device_ = rtcNewDevice(nullptr);
  if (!device_)
    throw std::runtime_error("Embree: cannot create a device (error " +
                             std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rtcSetDeviceErrorFunction(device_, &EmbreeDevice::on_error, this);
}

EmbreeDevice::~EmbreeDevice() {
  rtcReleaseDevice(device_);
}

void EmbreeDevice::on_error(void* self, RTCError code, const char* message) {
  auto* device = static_cast<EmbreeDevice*>(self);
  const std::lock_guard<std::mutex> lock(device->error_mutex_);
  if (device->error_ == RTC_ERROR_NONE) {
    device->error_ = code;
    device->error_message_ = message;
  }
}

void EmbreeDevice::check(const char* what) const {
  const std::lock_guard<std::mutex> lock(error_mutex_);
  if (error_ == RTC_ERROR_NONE) return;
  const std::string message = std::string("Embree error during ") + what + ": " +
                              (error_message_ ? error_message_ : "unknown") + " (code " +
                              std::to_string(static_cast<int>(error_)) + ")";
  error_ = RTC_ERROR_NONE;
  error_message_ = nullptr;
  throw std::runtime_error(message);
}

}  // namespace skinray
