// The five ways of producing a skinned vertex's shading normal (see skinning/README.md).
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace skinray {

enum class NormalMethod {
  kExact,       // paper eq. 1: (J t1) x (J t2), J = A + sum_i (p_i - v) g_i^T
  kEq2,         // blended inverse-transpose: A^{-T} n'
  kEq3,         // blend of inverse-transposes: (sum_i w_i Mbar_i^{-T}) n'
  kBlended,     // blended matrix, no inverse-transpose: A n'
  kRecomputed,  // face normals of the posed, welded mesh (the reference)
};

inline constexpr int kMethodCount = 5;
inline constexpr std::array<NormalMethod, kMethodCount> kAllMethods = {
    NormalMethod::kExact, NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended,
    NormalMethod::kRecomputed};

// "exact", "eq2", "eq3", "blended", "recomputed".
std::string_view method_name(NormalMethod method);
// A short human description, e.g. "blended inverse-transpose (eq. 2)".
std::string_view method_description(NormalMethod method);
std::optional<NormalMethod> parse_method(std::string_view name);
inline constexpr int method_index(NormalMethod method) {
  return static_cast<int>(method);
}

}  // namespace skinray
