#include "renderer/cli/turntable_setup.h"

namespace skinray::cli {

TurntableMotion turntable_motion(const LoadedCharacter& loaded, bool hold_time, int frame_count,
                                 float azimuth0_deg, float orbit_deg) {
  TurntableMotion motion;
  motion.frame_count = frame_count;
  motion.azimuth0_deg = azimuth0_deg;
  motion.orbit_deg = orbit_deg;
  if (loaded.animation >= 0 && !hold_time) {
    const Animation& animation = loaded.character.animations[loaded.animation];
    motion.start_time = animation.start_time();
    motion.end_time = animation.end_time();
  } else {
    motion.hold_time = loaded.time;
  }
  return motion;
}

}  // namespace skinray::cli
