// The skinning models and the ways of producing a skinned vertex's shading normal under each
// (see skinning/README.md), as one table: a method's name, description, the models it belongs to,
// its fallback chain, whether comparisons show it and its colour are written once, in
// kMethodFacts and kModelMethods below; every list, help text, caption and message that names
// methods is made from them.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace skinray {

// How rest positions are posed. glTF specifies linear blend skinning.
enum class SkinningModel {
  kLinearBlend,     // "lbs": v = sum_i w_i M_i v'
  kDualQuaternion,  // "dqs": scale/shear blended linearly, then the blended dual quaternion
};
inline constexpr std::array<SkinningModel, 2> kAllSkinnings = {SkinningModel::kLinearBlend,
                                                               SkinningModel::kDualQuaternion};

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
inline constexpr int method_index(NormalMethod method) {
  return static_cast<int>(method);
}

// Where a method's normal comes from.
enum class NormalSource {
  kSkinningLoop,  // per vertex, from the rest data and the bones (SkinningJob)
  kPosedMesh,     // from the posed mesh's faces (posing.h)
  kLimitSurface,  // the exact method on the limit surface's rest data (a reference only)
};

// What a method is, whatever the model.
struct MethodFacts {
  NormalMethod method;
  std::string_view name;  // "eq2": the command line's, the JSON keys', the captions'
  NormalSource source;
  std::array<double, 3> chart_colour;  // sRGB, 0..1: its curves and markers in charts
};

// What a method is under one skinning model: the model's methods are these rows, in the order
// every output lists them.
struct ModelMethod {
  SkinningModel skinning;
  NormalMethod method;
  std::string_view
      description;  // a caption's second line, e.g. "blended inverse-transpose (eq. 2)"
  // Where its normal is zero-length (degenerate_normal.h), the methods tried in turn before the
  // rest normal n', which is always defined.
  std::array<NormalMethod, 2> fallbacks;
  int fallback_count;
  bool compared;  // what a comparison shows against exact by default (compare, turntables)
  bool engine;    // what real-time engines use under the model (three.js, Unity, Blender)
};

inline constexpr std::array<MethodFacts, kMethodCount> kMethodFacts = {{
    {NormalMethod::kExact, "exact", NormalSource::kSkinningLoop, {0.0, 0.0, 0.0}},
    {NormalMethod::kEq2, "eq2", NormalSource::kSkinningLoop, {0.84, 0.15, 0.16}},
    {NormalMethod::kEq3, "eq3", NormalSource::kSkinningLoop, {1.0, 0.50, 0.05}},
    {NormalMethod::kBlended, "blended", NormalSource::kSkinningLoop, {0.12, 0.47, 0.71}},
    {NormalMethod::kRecomputed, "recomputed", NormalSource::kPosedMesh, {0.17, 0.63, 0.17}},
    {NormalMethod::kRotation, "rotation", NormalSource::kSkinningLoop, {0.58, 0.40, 0.74}},
    {NormalMethod::kLimit, "limit", NormalSource::kLimitSurface, {0.55, 0.34, 0.29}},
}};

inline constexpr std::array<ModelMethod, 8> kModelMethods = {{
    {SkinningModel::kLinearBlend,
     NormalMethod::kExact,
     "exact (eq. 1)",
     {NormalMethod::kEq2, NormalMethod::kBlended},
     2,
     false,
     false},
    {SkinningModel::kLinearBlend,
     NormalMethod::kEq2,
     "blended inverse-transpose (eq. 2)",
     {NormalMethod::kBlended},
     1,
     true,
     false},
    {SkinningModel::kLinearBlend,
     NormalMethod::kEq3,
     "blend of inverse-transposes (eq. 3)",
     {NormalMethod::kEq2, NormalMethod::kBlended},
     2,
     true,
     false},
    {SkinningModel::kLinearBlend, NormalMethod::kBlended, "blended matrix", {}, 0, false, true},
    {SkinningModel::kLinearBlend,
     NormalMethod::kRecomputed,
     "recomputed from posed mesh",
     {},
     0,
     false,
     false},
    {SkinningModel::kDualQuaternion,
     NormalMethod::kExact,
     "exact (DQS Jacobian)",
     {NormalMethod::kRotation},
     1,
     false,
     false},
    {SkinningModel::kDualQuaternion,
     NormalMethod::kRotation,
     "blended rotation",
     {},
     0,
     true,
     true},
    {SkinningModel::kDualQuaternion,
     NormalMethod::kRecomputed,
     "recomputed from posed mesh",
     {},
     0,
     false,
     false},
}};
// The limit reference's caption line (it is no model's method).
inline constexpr std::string_view kLimitDescription = "posed limit surface";

constexpr const MethodFacts& method_facts(NormalMethod method) {
  return kMethodFacts[method_index(method)];
}
// The row of `method` under `skinning`, or null when it is not one of the model's methods.
constexpr const ModelMethod* model_method(SkinningModel skinning, NormalMethod method) {
  for (const ModelMethod& row : kModelMethods)
    if (row.skinning == skinning && row.method == method) return &row;
  return nullptr;
}
constexpr bool skinning_has_method(SkinningModel skinning, NormalMethod method) {
  return model_method(skinning, method) != nullptr;
}

namespace detail {
template <SkinningModel S>
constexpr auto methods_of() {
  constexpr std::size_t count = [] {
    std::size_t n = 0;
    for (const ModelMethod& row : kModelMethods) n += row.skinning == S;
    return n;
  }();
  std::array<NormalMethod, count> methods{};
  std::size_t i = 0;
  for (const ModelMethod& row : kModelMethods)
    if (row.skinning == S) methods[i++] = row.method;
  return methods;
}
}  // namespace detail

// The methods of each model, in the order outputs list them (skinning_methods()).
inline constexpr auto kLinearBlendMethods = detail::methods_of<SkinningModel::kLinearBlend>();
inline constexpr auto kDualQuaternionMethods = detail::methods_of<SkinningModel::kDualQuaternion>();
constexpr std::span<const NormalMethod> skinning_methods(SkinningModel skinning) {
  if (skinning == SkinningModel::kDualQuaternion) return kDualQuaternionMethods;
  return kLinearBlendMethods;
}

// The fallback chain of `method` under `skinning` (empty for a method of another model).
constexpr std::span<const NormalMethod> method_fallbacks(NormalMethod method,
                                                         SkinningModel skinning) {
  const ModelMethod* row = model_method(skinning, method);
  if (row == nullptr) return {};
  return std::span(row->fallbacks).first(static_cast<std::size_t>(row->fallback_count));
}

// "lbs", "dqs".
std::string_view skinning_name(SkinningModel skinning);
// "linear blend skinning", "dual quaternion skinning".
std::string_view skinning_description(SkinningModel skinning);
std::optional<SkinningModel> parse_skinning(std::string_view name);
// "lbs, dqs": every model's name.
std::string skinning_choices();
// The models `names` name, each once. Throws InputError starting with `what` (the option or key
// and its value) and naming the choices (`several`: a list is allowed).
std::vector<SkinningModel> skinning_models(const std::vector<std::string>& names,
                                           const std::string& what, bool several);
// "lbs", "dqs" or (with `several`) a comma-separated list of different models, given to `what`
// (--skinning, a SPEC's key). Throws InputError naming `what`, the value and the choices for
// anything else.
std::vector<SkinningModel> parse_skinning_list(const std::string& text, const std::string& what,
                                               bool several);

// The method real-time engines use under the model: LBS `blended` (three.js,
// glTF-Sample-Viewer), DQS `rotation`.
NormalMethod engine_method(SkinningModel skinning);
// The methods a comparison shows against exact by default: LBS eq2, eq3 (the paper's); DQS
// rotation.
std::vector<NormalMethod> default_compared_methods(
    SkinningModel skinning = SkinningModel::kLinearBlend);

// "exact", "eq2", "eq3", "blended", "recomputed", "rotation", "limit".
constexpr std::string_view method_name(NormalMethod method) {
  return method_facts(method).name;
}
// The model's description of the method (a caption's second line), e.g.
// "blended inverse-transpose (eq. 2)"; exact's names the model; the limit's is
// kLimitDescription; a method of the other model takes that model's.
std::string_view method_description(NormalMethod method,
                                    SkinningModel skinning = SkinningModel::kLinearBlend);
std::optional<NormalMethod> parse_method(std::string_view name);

// The names of `methods` joined by `separator`, with `last` before the last one ("eq2 and eq3"
// with last " and ").
std::string join_method_names(std::span<const NormalMethod> methods,
                              std::string_view separator = ", ", std::string_view last = ", ");
// "exact, eq2, eq3, blended, recomputed": the methods of `skinning`, joined as above
// ("exact, rotation or recomputed" with last " or ").
std::string method_list(SkinningModel skinning, std::string_view separator = ", ",
                        std::string_view last = ", ");
// The methods of `skinning` and their descriptions, one per line ("  eq2         blended
// inverse-transpose (eq. 2)"), for help texts.
std::string method_table_text(SkinningModel skinning);
// "exact, eq2, eq3, blended or recomputed; with --skinning dqs: exact, rotation or recomputed":
// what --method takes.
std::string method_choices_text();

// The method `name` given to `what` (an option or a SPEC key, e.g. "--method") under `skinning`.
// Throws InputError naming `what`, the value and the model's methods for an unknown name or a
// method of the other model.
NormalMethod method_for_skinning(std::string_view name, std::string_view what,
                                 SkinningModel skinning = SkinningModel::kLinearBlend);

}  // namespace skinray
