// What a loaded character's notes say, for the loader's tests.
#pragma once

#include <algorithm>
#include <string>

#include "skinning/character.h"

namespace skinray::test {

// Every note, one per line (for failure messages).
inline std::string all_notes(const Character& character) {
  std::string out;
  for (const std::string& note : character.notes) out += note + "\n";
  return out;
}

// Some note contains `text`.
inline bool note_contains(const Character& character, const std::string& text) {
  return std::any_of(character.notes.begin(), character.notes.end(),
                     [&](const std::string& note) { return note.find(text) != std::string::npos; });
}

}  // namespace skinray::test
