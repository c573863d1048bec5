// Which methods give the same normals on a pose, and where a method's normals flip: what a still
// and the statistics say instead of showing identical panels or a lone "max 145 deg".
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// Two methods agree when no vertex's normals differ by more than this: float precision of unit
// normals (about 1e-5 degrees) with a wide margin, far below any visible difference.
inline constexpr double kAgreementDeg = 1e-3;

// Beyond this angle to exact a normal faces away from the true surface: flipped.
inline constexpr double kFlippedDeg = 90.0;

// True when every vertex of every skinned part has exactly one joint of nonzero weight (and
// parts without a skin are rigid anyway): a rigid skin. Where its bones do not scale unevenly
// every method then gives exact's normal (agreeing_methods measures it).
bool rigid_skin(const PreparedCharacter& prepared);

// The largest angle (degrees) between methods `a` and `b` over the vertices of the parts that
// are not flat-shaded (every method gives the face normal there); 0 without such vertices.
// `posed` must hold both.
double largest_angle_between(const PreparedCharacter& prepared, const PosedCharacter& posed,
                             NormalMethod a, NormalMethod b);

// `methods` split into groups that agree (kAgreementDeg) with their group's first, each group in
// the order given and the groups in the order of their first: {{exact}, {eq2}, {eq3, blended}}
// when eq3 and blended agree. `posed` must hold every method.
std::vector<std::vector<NormalMethod>> agreeing_methods(const PreparedCharacter& prepared,
                                                        const PosedCharacter& posed,
                                                        std::span<const NormalMethod> methods);

// "eq3 = blended": a group's names joined by " = ".
std::string joined_names(std::span<const NormalMethod> group);

// `methods` with each group of agreeing methods (`groups`, agreeing_methods) reduced to its first
// member among `methods`, labelled by the group's names ("eq3 = blended"): one row or curve for
// methods that give the same normals. Methods in no group keep their own name.
struct LabelledMethod {
  NormalMethod method;
  std::string label;
};
std::vector<LabelledMethod> one_per_group(std::span<const NormalMethod> methods,
                                          const std::vector<std::vector<NormalMethod>>& groups);

// Where `method` flips: per joint region (skinning/joint_regions.h) with a vertex more than
// kFlippedDeg from exact, the count of such vertices, most first (node order on a tie).
struct FlippedRegion {
  int node = -1;
  std::size_t vertices = 0;
};
std::vector<FlippedRegion> flipped_regions(const PreparedCharacter& prepared,
                                           const PosedCharacter& posed, NormalMethod method);

// "eq2 has 12 vertices more than 90 degrees from exact, at upper_leg (8), spine (4)": the
// regions most first, at most 8 named ("and 3 more joints").
std::string flipped_summary(const Character& character, NormalMethod method,
                            std::span<const FlippedRegion> regions);

// What a still, `stats` and a report say of a pose's methods: which agree, whether the skin is
// rigid, and where each method flips.
struct MethodAgreement {
  // exact, then `methods` (exact left out of them), in groups that agree (agreeing_methods).
  std::vector<std::vector<NormalMethod>> groups;
  bool rigid_skin = false;  // rigid_skin()
  // Each method but exact with a vertex more than kFlippedDeg from exact: flipped_regions().
  std::vector<std::pair<NormalMethod, std::vector<FlippedRegion>>> flipped;
  // agreement_note(groups, rigid_skin).
  std::string note;
};
// `posed` must hold exact and every method.
MethodAgreement method_agreement(const PreparedCharacter& prepared, const PosedCharacter& posed,
                                 std::span<const NormalMethod> methods);

// What is said when methods agree: with every method in exact's group "rigid skin: every
// method gives the same normals" (rigid) or "every method gives the same normals here"; else
// per further group of several, "eq3 = blended here: no bone scales" when that group is eq3 and
// blended (they differ only through bone scales and shears), "A = B here" otherwise, joined by
// "; "; "" when nothing agrees.
std::string agreement_note(const std::vector<std::vector<NormalMethod>>& groups, bool rigid_skin);

}  // namespace skinray
