// What the normal methods are measured against (--reference exact|recomputed|limit), which rest
// normals they start from (--rest-normals) and the preparation that needs: the limit surface is
// built only for a limit reference or limit rest normals.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "scenes/character_request.h"
#include "scenes/limit_surface.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// The choices as given (the command line's options, a SPEC case's keys).
struct ReferenceOptions {
  std::string reference = "exact";  // exact | recomputed | limit
  std::string rest_normals;         // authored | limit; empty: limit with --reference limit
  bool no_limit_creases = false;    // --no-limit-creases
};

struct Reference {
  NormalMethod method = NormalMethod::kExact;  // kExact, kRecomputed or kLimit
  RestNormals rest_normals = RestNormals::kAuthored;
  LimitOptions limit;
  // The limit surface is built for the reference or for the rest normals.
  bool needs_limit() const {
    return method == NormalMethod::kLimit || rest_normals == RestNormals::kLimit;
  }
};
// Throws InputError naming the option, the value and the choices.
Reference parse_reference(const ReferenceOptions& options);

// prepare_character, with the limit surface when `reference` needs it.
PreparedCharacter prepare_for_reference(const LoadedCharacter& loaded, const Reference& reference);

// The methods to pose: `methods`, plus exact, the reference, and kLimit whenever the limit is
// built (then vs_limit is reported with --rest-normals limit alone too).
std::vector<NormalMethod> methods_with_reference(std::span<const NormalMethod> methods,
                                                 const Reference& reference);

// The options that give `reference` (" --reference limit --no-limit-creases"; "" for the
// defaults), for the commands a report names.
std::string reference_flags(const Reference& reference);

// What a still's title or a report says of the reference: "" for exact, else e.g.
// "   errors against the posed limit surface (rest normals: limit)".
std::string reference_note(const Reference& reference);

}  // namespace skinray
