// How a turntable command turns the loaded character into frame times and camera angles: the
// animation plays once over the frames, or --time holds one pose. Shared by `turntable` and
// `report` (its short GIF).
#pragma once

#include "renderer/cli/character_options.h"
#include "renderer/turntable/turntable.h"

namespace skinray::cli {

// The motion of `frame_count` frames from `azimuth0_deg`, turning `orbit_deg`: over the whole
// animation, or holding loaded.time when `hold_time` (the user gave --time) or there is none.
TurntableMotion turntable_motion(const LoadedCharacter& loaded, bool hold_time, int frame_count,
                                 float azimuth0_deg, float orbit_deg);

}  // namespace skinray::cli
