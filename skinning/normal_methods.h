// The skinning models and the ways of producing a skinned vertex's shading normal under each
// (see skinning/README.md).
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>

namespace skinray {

// How rest positions are posed. glTF specifies linear blend skinning.
enum class SkinningModel {
  kLinearBlend,     // "lbs": v = sum_i w_i M_i v'
  kDualQuaternion,  // "dqs": scale/shear blended linearly, then the blended dual quaternion
};

enum class NormalMethod {
  kExact,       // the Jacobian J of the model's map: (J t1) x (J t2) (LBS: paper eq. 1)
  kEq2,         // LBS, blended inverse-transpose: A^{-T} n'
  kEq3,         // LBS, blend of inverse-transposes: (sum_i w_i Mbar_i^{-T}) n'
  kBlended,     // LBS, blended matrix, no inverse-transpose: A n'
  kRecomputed,  // face normals of the posed, welded mesh (the reference)
  kRotation,    // DQS, what engines do: the blended rotation times cof(S) n' (S^{-T} n', S the
                // blended scale/shear; cof follows the winding where S mirrors, as eq2's does)
  kLimit,       // a reference, no model's method: the normal of the posed Loop limit surface of
                // the rest mesh (PreparedCharacter::limit_parts; skinning/README.md)
};

inline constexpr int kMethodCount = 7;
// Every method of every model and the references, in enum order (tables indexed by
// method_index).
inline constexpr std::array<NormalMethod, kMethodCount> kAllMethods = {
    NormalMethod::kExact,      NormalMethod::kEq2,      NormalMethod::kEq3,  NormalMethod::kBlended,
    NormalMethod::kRecomputed, NormalMethod::kRotation, NormalMethod::kLimit};

// The methods of each model, in the order outputs list them (skinning_methods()).
inline constexpr std::array<NormalMethod, 5> kLinearBlendMethods = {
    NormalMethod::kExact, NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended,
    NormalMethod::kRecomputed};
inline constexpr std::array<NormalMethod, 3> kDualQuaternionMethods = {
    NormalMethod::kExact, NormalMethod::kRotation, NormalMethod::kRecomputed};

// "lbs", "dqs".
std::string_view skinning_name(SkinningModel skinning);
// "linear blend skinning", "dual quaternion skinning".
std::string_view skinning_description(SkinningModel skinning);
std::optional<SkinningModel> parse_skinning(std::string_view name);
// kLinearBlendMethods or kDualQuaternionMethods.
constexpr std::span<const NormalMethod> skinning_methods(SkinningModel skinning) {
  if (skinning == SkinningModel::kDualQuaternion) return kDualQuaternionMethods;
  return kLinearBlendMethods;
}
constexpr bool skinning_has_method(SkinningModel skinning, NormalMethod method) {
  for (NormalMethod m : skinning_methods(skinning))
    if (m == method) return true;
  return false;
}
// The method real-time engines use under the model: LBS `blended` (three.js,
// glTF-Sample-Viewer), DQS `rotation`.
NormalMethod engine_method(SkinningModel skinning);

// "exact", "eq2", "eq3", "blended", "recomputed", "rotation", "limit".
std::string_view method_name(NormalMethod method);
// A short human description, e.g. "blended inverse-transpose (eq. 2)"; exact's names the model.
std::string_view method_description(NormalMethod method,
                                    SkinningModel skinning = SkinningModel::kLinearBlend);
std::optional<NormalMethod> parse_method(std::string_view name);
inline constexpr int method_index(NormalMethod method) {
  return static_cast<int>(method);
}

}  // namespace skinray
