#include "skinning/normal_methods.h"

namespace skinray {

std::string_view method_name(NormalMethod method) {
  switch (method) {
    case NormalMethod::kExact:
      return "exact";
    case NormalMethod::kEq2:
      return "eq2";
    case NormalMethod::kEq3:
      return "eq3";
    case NormalMethod::kBlended:
      return "blended";
    case NormalMethod::kRecomputed:
      return "recomputed";
  }
  return "?";
}

std::string_view method_description(NormalMethod method) {
  switch (method) {
    case NormalMethod::kExact:
      return "exact (eq. 1)";
    case NormalMethod::kEq2:
      return "blended inverse-transpose (eq. 2)";
    case NormalMethod::kEq3:
      return "blend of inverse-transposes (eq. 3)";
    case NormalMethod::kBlended:
      return "blended matrix";
    case NormalMethod::kRecomputed:
      return "recomputed from posed mesh";
  }
  return "?";
}

std::optional<NormalMethod> parse_method(std::string_view name) {
  for (NormalMethod m : kAllMethods)
    if (method_name(m) == name) return m;
  return std::nullopt;
}

}  // namespace skinray
