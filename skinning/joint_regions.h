// Which joint each vertex belongs to: the one with its largest skin weight. Per-joint error
// statistics (stats --by-joint) and close-ups (compare --focus) group vertices by it.
#pragma once

#include <string>
#include <vector>

#include "skinning/character.h"
#include "skinning/posing.h"

namespace skinray {

// Per part (parallel to prepared.parts), per prepared vertex: the node index (into
// Character::nodes) of the joint with the vertex's largest weight, the first slot on a tie. A
// rigid part (no skin) belongs to its own node; a part with no node gets -1.
std::vector<std::vector<int>> dominant_joint_nodes(const PreparedCharacter& prepared);

// The node's name from the file, or "node N" when it has none; "(none)" for -1.
std::string joint_label(const Character& character, int node);

}  // namespace skinray
