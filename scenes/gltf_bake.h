// skinray bake: the exact method's rest data carried into a glTF file that any engine loads
// (skinning/README.md, "Exact normals in an engine"). The file is patched, not re-serialized:
// its JSON gets new accessors, buffer views and attributes, and the data is appended (to the
// .glb's BIN chunk, or as a new buffer); every original byte range stays as it was.
//
// Per baked primitive (skinned, with NORMAL), ceil(K / 4) sets n of VEC4 attributes:
//   _EXACT_JOINTS_n   UNSIGNED_SHORT  the exact influence list's joints (skin joint indices),
//                                     the zero-weight bones of the one-ring included
//   _EXACT_WEIGHTS_n  FLOAT           their weights (0 for the one-ring's bones; sum 1)
//   _EXACT_A_n, _EXACT_B_n            a_i = g_i . t1, b_i = g_i . t2 per slot, in the frame
//                                     (t1, t2) = tangent_frame(NORMAL): FLOAT, or SHORT/BYTE
//                                     normalized times extras.skinray_exact.gradient_scale
// and NORMAL, repointed to the unit rest normals the data was made with. The primitive's
// extras.skinray_exact says what was baked.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "skinning/character.h"
#include "skinning/posing.h"
#include "skinning/rest_preparation.h"

namespace skinray {

enum class BakePrecision { kFloat, kSnorm16, kSnorm8 };
// "float", "snorm16", "snorm8"; parse_bake_precision throws InputError naming the choices.
const char* bake_precision_name(BakePrecision precision);
BakePrecision parse_bake_precision(const std::string& text);

struct BakeOptions {
  BakePrecision precision = BakePrecision::kFloat;
  // Files with morph targets are refused unless this is set: the baked data is then the skin's
  // exact term alone, and extras.skinray_exact.morphs says "ignored".
  bool ignore_morphs = false;
  // What messages call the input: "" for its path (`bake --scene` names the built-in).
  std::string label;
};

struct BakeReport {
  std::size_t primitives = 0, vertices = 0;  // baked (each glTF primitive once)
  std::size_t skipped_primitives = 0;        // unskinned or without NORMAL (flat)
  std::size_t morph_primitives = 0;          // baked with their morph targets ignored
  int influences = 0;                        // most slots per vertex over the baked primitives
  std::size_t capped_vertices = 0;           // extended lists longer than the cap
  double dropped_gradient_max = 0.0;         // largest |g| the cap dropped
  std::size_t bytes = 0;                     // appended data
};

// Throws InputError unless `out` ends in .glb or .gltf (any case): what bake_gltf writes, checked
// by the command before any work.
void check_bake_output(const std::filesystem::path& out);

// Writes `out` (.glb or .gltf) from `in`, the file `character` was loaded from with
// TangentGeneration::kNone (so that every part's vertices are the file's), and `prepared`, its
// rest data. Throws InputError (nothing written) on a file it cannot bake: morph targets
// without ignore_morphs, Draco-compressed primitives, a part whose vertices are not the file's,
// a .gltf output in another folder than a .gltf input with external URIs, extras that are not
// an object.
BakeReport bake_gltf(const std::filesystem::path& in, const Character& character,
                     const PreparedCharacter& prepared, const std::filesystem::path& out,
                     const BakeOptions& options);

}  // namespace skinray
