#include "skinning/error_over_time.h"

#include <algorithm>
#include <string>

namespace skinray {

std::vector<double> evenly_spaced_times(const Animation& animation, int samples) {
  if (samples < 2)
    throw InputError("error over time needs at least 2 samples, not " + std::to_string(samples));
  const double end = animation.end_time();  // the clip is [0, end]
  std::vector<double> times(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) times[static_cast<std::size_t>(i)] = end * i / (samples - 1);
  times.back() = end;  // exactly, whatever the rounding
  return times;
}

TimeErrorStats errors_at(const PreparedCharacter& prepared, int animation, double time,
                         std::span<const NormalMethod> methods, const ParallelRanges& parallel,
                         SkinningModel skinning) {
  std::vector<NormalMethod> posed_methods(methods.begin(), methods.end());
  if (std::find(posed_methods.begin(), posed_methods.end(), NormalMethod::kExact) ==
      posed_methods.end())
    posed_methods.push_back(NormalMethod::kExact);
  const PosedCharacter posed =
      pose_at(prepared, animation, time, posed_methods, parallel, skinning);
  const VertexGroups everything = one_group(prepared);
  TimeErrorStats at;
  at.time = time;
  for (NormalMethod m : methods)
    at.vs_exact[method_index(m)] =
        summarize_angles(grouped_angles(prepared, posed, m, NormalMethod::kExact, everything)[0]);
  return at;
}

std::vector<TimeErrorStats> error_over_time(const PreparedCharacter& prepared, int animation,
                                            int samples, std::span<const NormalMethod> methods,
                                            const ParallelRanges& parallel,
                                            SkinningModel skinning) {
  const Character& character = *prepared.character;
  if (animation < 0 || static_cast<std::size_t>(animation) >= character.animations.size())
    throw InputError("error over time needs an animation; '" + character.source + "' has " +
                     (character.animations.empty() ? std::string("none")
                                                   : "no animation #" + std::to_string(animation)));
  std::vector<TimeErrorStats> result;
  for (double time : evenly_spaced_times(character.animations[animation], samples))
    result.push_back(errors_at(prepared, animation, time, methods, parallel, skinning));
  return result;
}

}  // namespace skinray
