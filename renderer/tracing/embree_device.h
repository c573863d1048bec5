// The one Embree device of a process, with errors routed to an exception.
#pragma once

#include <mutex>

#include <embree3/rtcore.h>

namespace skinray {

// Owns an RTCDevice. Embree reports errors through rtcSetDeviceErrorFunction; the callback
// records the first one and check() throws it as std::runtime_error.
class EmbreeDevice {
 public:
  EmbreeDevice();
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice get() const { return device_; }
  // Throws if Embree reported an error since the last check.
  void check(const char* what) const;

 private:
  static void on_error(void* self, RTCError code, const char* message);
  RTCDevice device_ = nullptr;
  // Embree may report from its worker threads during a commit.
  mutable std::mutex error_mutex_;
  mutable RTCError error_ = RTC_ERROR_NONE;
  mutable const char* error_message_ = nullptr;
};

}  // namespace skinray
