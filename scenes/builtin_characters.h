// Procedural characters that need no file: smooth, with an animation, and a tessellation
// parameter so tests can refine them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "skinning/character.h"

namespace skinray {

inline constexpr std::string_view kDefaultBuiltinCharacter = "arm";
inline constexpr int kDefaultBuiltinResolution = 48;

// "arm", "twist", "scale".
std::vector<std::string> builtin_character_names();

// `resolution`: segments around the circumference (16..128 must work; rings along the length
// scale with it). Throws InputError for an unknown name or a resolution outside 3..1024.
Character make_builtin_character(std::string_view name, int resolution = kDefaultBuiltinResolution);

}  // namespace skinray
