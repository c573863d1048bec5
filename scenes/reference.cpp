#include "scenes/reference.h"

#include <algorithm>

#include "skinning/base/input_error.h"

namespace skinray {

Reference parse_reference(const ReferenceOptions& options) {
  Reference reference;
  const std::optional<NormalMethod> method = parse_method(options.reference);
  if (!method || (*method != NormalMethod::kExact && *method != NormalMethod::kRecomputed &&
                  *method != NormalMethod::kLimit))
    throw InputError("--reference " + options.reference +
                     ": unknown reference (one of exact, recomputed, limit)");
  reference.method = *method;
  const std::string& rest = options.rest_normals;
  if (!rest.empty() && rest != "authored" && rest != "limit")
    throw InputError("--rest-normals " + rest + ": unknown choice (authored or limit)");
  const bool limit_rest = rest.empty() ? reference.method == NormalMethod::kLimit : rest == "limit";
  reference.rest_normals = limit_rest ? RestNormals::kLimit : RestNormals::kAuthored;
  reference.limit.hard_edge_creases = !options.no_limit_creases;
  if (options.no_limit_creases && !reference.needs_limit())
    throw InputError(
        "--no-limit-creases: there is no limit surface without --reference limit or "
        "--rest-normals limit");
  return reference;
}

PreparedCharacter prepare_for_reference(const LoadedCharacter& loaded, const Reference& reference) {
  if (!reference.needs_limit()) return prepare_character(loaded.character, loaded.prepare_options);
  return prepare_character_with_limit(loaded.character, loaded.prepare_options,
                                      reference.rest_normals, reference.limit);
}

std::vector<NormalMethod> methods_with_reference(std::span<const NormalMethod> methods,
                                                 const Reference& reference) {
  std::vector<NormalMethod> out(methods.begin(), methods.end());
  for (NormalMethod m : {NormalMethod::kExact, reference.method})
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  // Built for the rest normals alone, the limit is measured against too.
  if (reference.needs_limit() &&
      std::find(out.begin(), out.end(), NormalMethod::kLimit) == out.end())
    out.push_back(NormalMethod::kLimit);
  return out;
}

std::string reference_flags(const Reference& reference) {
  std::string flags;
  if (reference.method != NormalMethod::kExact)
    flags += " --reference " + std::string(method_name(reference.method));
  const RestNormals implied =
      reference.method == NormalMethod::kLimit ? RestNormals::kLimit : RestNormals::kAuthored;
  if (reference.rest_normals != implied)
    flags += reference.rest_normals == RestNormals::kLimit ? " --rest-normals limit"
                                                           : " --rest-normals authored";
  if (reference.needs_limit() && !reference.limit.hard_edge_creases) flags += " --no-limit-creases";
  return flags;
}

std::string reference_note(const Reference& reference) {
  std::string note;
  if (reference.method == NormalMethod::kRecomputed)
    note = "   errors against the posed mesh's face normals";
  else if (reference.method == NormalMethod::kLimit)
    note = "   errors against the posed limit surface";
  if (reference.rest_normals == RestNormals::kLimit)
    note += note.empty() ? "   rest normals: limit surface" : " (rest normals: limit)";
  return note;
}

}  // namespace skinray
