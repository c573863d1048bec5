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
    case NormalMethod::kRotation:
      return "rotation";
    case NormalMethod::kLimit:
      return "limit";
  }
  return "?";
}

std::string_view method_description(NormalMethod method, SkinningModel skinning) {
  switch (method) {
    case NormalMethod::kExact:
      return skinning == SkinningModel::kDualQuaternion ? "exact (DQS Jacobian)" : "exact (eq. 1)";
    case NormalMethod::kEq2:
      return "blended inverse-transpose (eq. 2)";
    case NormalMethod::kEq3:
      return "blend of inverse-transposes (eq. 3)";
    case NormalMethod::kBlended:
      return "blended matrix";
    case NormalMethod::kRecomputed:
      return "recomputed from posed mesh";
    case NormalMethod::kRotation:
      return "blended rotation";
    case NormalMethod::kLimit:
      return "posed limit surface";
  }
  return "?";
}

std::optional<NormalMethod> parse_method(std::string_view name) {
  for (NormalMethod m : kAllMethods)
    if (method_name(m) == name) return m;
  return std::nullopt;
}

std::string_view skinning_name(SkinningModel skinning) {
  return skinning == SkinningModel::kDualQuaternion ? "dqs" : "lbs";
}

std::string_view skinning_description(SkinningModel skinning) {
  return skinning == SkinningModel::kDualQuaternion ? "dual quaternion skinning"
                                                    : "linear blend skinning";
}

std::optional<SkinningModel> parse_skinning(std::string_view name) {
  for (SkinningModel s : {SkinningModel::kLinearBlend, SkinningModel::kDualQuaternion})
    if (skinning_name(s) == name) return s;
  return std::nullopt;
}

NormalMethod engine_method(SkinningModel skinning) {
  return skinning == SkinningModel::kDualQuaternion ? NormalMethod::kRotation
                                                    : NormalMethod::kBlended;
}

}  // namespace skinray
