// A name a person typed against the names it may have meant: the command line's commands and
// options, the file's joints and animations. One matcher, so that every lookup refuses and
// suggests alike: an exact name is taken; anything else is refused, naming the few names it
// most likely meant, or listing a bounded number of them.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace skinray {

// The candidate closest to `word` by edit distance (insertions, deletions and substitutions of
// one character, and swaps of two neighbours), when it is at most a third of the word's length
// (at least 1, at most 3); "" when none is that close. On a tie, the first candidate.
std::string closest_name(const std::string& word, const std::vector<std::string>& candidates);

// Which of `names` `given` names, by the first rule that any name meets:
//   1. equal (the first such name alone: `exact`);
//   2. equal ignoring case ("walk" for "Walk");
//   3. equal ignoring case and a namespace prefix ending in ':', '|' or '_' on either side
//      ("LeftArm" for "mixamorig:LeftArm", "Armature|Walk" or "mixamorig_LeftArm");
//   4. closest by edit distance (closest_name's rule, ignoring case, and also between the names
//      without their prefixes): every name at the smallest distance.
// Empty names (unnamed animations) match only by rule 1. `names` empty: no match.
struct NameMatch {
  bool exact = false;
  std::vector<std::size_t> names;  // indices into `names`, in their order
};
NameMatch match_name(std::string_view given, std::span<const std::string> names);

// How many names a refusal lists at most.
inline constexpr std::size_t kListedNames = 10;

// The refusal of `given` (not matched exactly) as a `what` ("joint", "animation") among `names`:
//   "no joint 'LeftArm'; did you mean 'mixamorig:LeftArm'?" (one match),
//   "no joint 'Arm'; did you mean 'Left_Arm' or 'Right_Arm'?" (a few),
//   "no joint 'zzz'; the joints are: a, b, ... and 57 more (HINT)" (none),
// at most kListedNames names each time, the rest counted (and `more_hint` said where to see them
// all). Suggestions are quoted; `listed` is how the full list shows each name (empty: the name).
// Names are made printable.
std::string unmatched_name_message(std::string_view what, std::string_view given,
                                   std::span<const std::string> names, const NameMatch& match,
                                   std::string_view more_hint,
                                   std::span<const std::string> listed = {});

}  // namespace skinray
