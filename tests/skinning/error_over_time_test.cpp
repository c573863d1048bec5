// Error over time: evenly spaced samples over 0..end (a glTF clip starts at 0), each what posing at
// that time and the one-time statistics give; on the arm, which bends most at 1 s, the worst p95 is
// at 1 s.
#include "skinning/error_over_time.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/builtin_characters.h"
#include "skinning/angle_error.h"
#include "skinning/base/input_error.h"

namespace skinray {
namespace {

TEST(ErrorOverTime, TimesAreEvenlySpacedFromZeroToEndInclusive) {
  // Keys from 0.5 s: the clip still starts at 0, where every channel holds its first key.
  Animation animation;
  AnimationChannel channel;
  channel.times = {0.5f, 1.25f, 2.0f};
  channel.values.resize(3);
  animation.channels.push_back(channel);
  EXPECT_EQ(evenly_spaced_times(animation, 5), (std::vector<double>{0.0, 0.5, 1.0, 1.5, 2.0}));
  EXPECT_EQ(evenly_spaced_times(animation, 2), (std::vector<double>{0.0, 2.0}));
  EXPECT_THROW(evenly_spaced_times(animation, 1), InputError);
}

TEST(ErrorOverTime, APoseAtZeroIsSampledAtZeroOnly) {
  // Every channel one key at 0: the clip is [0, 0], and every sample is that pose's time.
  Animation pose;
  AnimationChannel channel;
  channel.times = {0.0f};
  channel.values.resize(1);
  pose.channels.push_back(channel);
  EXPECT_EQ(evenly_spaced_times(pose, 3), (std::vector<double>{0.0, 0.0, 0.0}));
}

TEST(ErrorOverTime, EachSampleIsTheOneTimeStatisticsAtItsTime) {
  const Character arm = make_builtin_character("arm", 12);
  const PreparedCharacter prepared = prepare_character(arm);
  const std::vector<NormalMethod> methods = {NormalMethod::kEq2, NormalMethod::kBlended};
  const std::vector<TimeErrorStats> over_time = error_over_time(prepared, 0, 5, methods);
  ASSERT_EQ(over_time.size(), 5u);
  // The literal slow way: pose every method at each time and summarize the whole character.
  for (std::size_t i = 0; i < over_time.size(); ++i) {
    const double time = 2.0 * static_cast<double>(i) / 4.0;  // the bend runs from 0 to 2 s
    EXPECT_DOUBLE_EQ(over_time[i].time, time);
    const PosedCharacter posed = pose_at(prepared, 0, time, kLinearBlendMethods);
    const CharacterErrorStats expected =
        character_error_stats(prepared, posed, kLinearBlendMethods);
    for (NormalMethod m : methods) {
      const int k = method_index(m);
      SCOPED_TRACE(std::string(method_name(m)) + " at " + std::to_string(time));
      EXPECT_EQ(over_time[i].vs_exact[k].count, expected.vs_exact[k].count);
      EXPECT_DOUBLE_EQ(over_time[i].vs_exact[k].mean_deg, expected.vs_exact[k].mean_deg);
      EXPECT_DOUBLE_EQ(over_time[i].vs_exact[k].p95_deg, expected.vs_exact[k].p95_deg);
      EXPECT_DOUBLE_EQ(over_time[i].vs_exact[k].max_deg, expected.vs_exact[k].max_deg);
    }
  }
  // The elbow bends 0 -> 120 -> 0 degrees: the worst eq2 p95 is at the 1 s sample, and the rest
  // pose at either end is exact.
  const int eq2 = method_index(NormalMethod::kEq2);
  const auto worst = std::max_element(over_time.begin(), over_time.end(),
                                      [eq2](const TimeErrorStats& a, const TimeErrorStats& b) {
                                        return a.vs_exact[eq2].p95_deg < b.vs_exact[eq2].p95_deg;
                                      });
  EXPECT_DOUBLE_EQ(worst->time, 1.0);
  EXPECT_GT(worst->vs_exact[eq2].p95_deg, 1.0);
  EXPECT_LT(over_time.front().vs_exact[eq2].max_deg, 1e-3);
  EXPECT_LT(over_time.back().vs_exact[eq2].max_deg, 1e-3);
}

TEST(ErrorOverTime, ACharacterWithoutAnimationIsAnInputError) {
  Character arm = make_builtin_character("arm", 12);
  arm.animations.clear();
  const PreparedCharacter prepared = prepare_character(arm);
  EXPECT_THROW(error_over_time(prepared, 0, 4, kLinearBlendMethods), InputError);
  EXPECT_THROW(error_over_time(prepared, -1, 4, kLinearBlendMethods), InputError);
}

}  // namespace
}  // namespace skinray
