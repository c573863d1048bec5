#include "skinning/normal_methods.h"

#include <cstdio>

#include "skinning/base/input_error.h"

namespace skinray {

std::string_view skinning_name(SkinningModel skinning) {
  return skinning == SkinningModel::kDualQuaternion ? "dqs" : "lbs";
}

std::string_view skinning_description(SkinningModel skinning) {
  return skinning == SkinningModel::kDualQuaternion ? "dual quaternion skinning"
                                                    : "linear blend skinning";
}

std::optional<SkinningModel> parse_skinning(std::string_view name) {
  for (SkinningModel s : kAllSkinnings)
    if (skinning_name(s) == name) return s;
  return std::nullopt;
}

std::string skinning_choices() {
  std::string names;
  for (SkinningModel s : kAllSkinnings)
    names += (names.empty() ? "" : ", ") + std::string(skinning_name(s));
  return names;
}

std::vector<SkinningModel> skinning_models(const std::vector<std::string>& names,
                                           const std::string& what, bool several) {
  std::vector<SkinningModel> models;
  if (names.empty()) throw InputError(what + ": no skinning (one of " + skinning_choices() + ")");
  for (const std::string& name : names) {
    const std::optional<SkinningModel> model = parse_skinning(name);
    if (!model)
      throw InputError(what + ": unknown skinning '" + name + "' (one of " + skinning_choices() +
                       (several ? ", or a list of them" : "") + ")");
    for (SkinningModel m : models)
      if (m == *model)
        throw InputError(what + ": " + name + " is given twice (choices: " + skinning_choices() +
                         ")");
    models.push_back(*model);
  }
  return models;
}

std::vector<SkinningModel> parse_skinning_list(const std::string& text, const std::string& what,
                                               bool several) {
  std::vector<std::string> names;
  for (std::size_t begin = 0;;) {
    const std::size_t end = text.find(',', begin);
    names.push_back(text.substr(begin, end == std::string::npos ? end : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  const std::vector<SkinningModel> models = skinning_models(names, what, several);
  if (models.size() > 1 && !several)
    throw InputError(what + ": this command takes one skinning (one of " + skinning_choices() +
                     "); only compare takes a list such as lbs,dqs");
  return models;
}

NormalMethod engine_method(SkinningModel skinning) {
  for (const ModelMethod& row : kModelMethods)
    if (row.skinning == skinning && row.engine) return row.method;
  return NormalMethod::kExact;
}

std::vector<NormalMethod> default_compared_methods(SkinningModel skinning) {
  std::vector<NormalMethod> methods;
  for (const ModelMethod& row : kModelMethods)
    if (row.skinning == skinning && row.compared) methods.push_back(row.method);
  return methods;
}

std::string_view method_description(NormalMethod method, SkinningModel skinning) {
  if (method == NormalMethod::kLimit) return kLimitDescription;
  if (const ModelMethod* row = model_method(skinning, method)) return row->description;
  for (const ModelMethod& row : kModelMethods)
    if (row.method == method) return row.description;
  return "?";
}

std::optional<NormalMethod> parse_method(std::string_view name) {
  for (const MethodFacts& facts : kMethodFacts)
    if (facts.name == name) return facts.method;
  return std::nullopt;
}

std::string join_method_names(std::span<const NormalMethod> methods, std::string_view separator,
                              std::string_view last) {
  std::string names;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    if (i > 0) names += i + 1 == methods.size() ? last : separator;
    names += method_name(methods[i]);
  }
  return names;
}

std::string method_list(SkinningModel skinning, std::string_view separator, std::string_view last) {
  return join_method_names(skinning_methods(skinning), separator, last);
}

std::string method_table_text(SkinningModel skinning) {
  std::string text;
  for (NormalMethod m : skinning_methods(skinning)) {
    char line[128];
    std::snprintf(line, sizeof line, "  %-11s %s%s\n", std::string(method_name(m)).c_str(),
                  std::string(method_description(m, skinning)).c_str(),
                  model_method(skinning, m)->engine ? " (what real-time engines do)" : "");
    text += line;
  }
  return text;
}

std::string method_choices_text() {
  return method_list(SkinningModel::kLinearBlend, ", ", " or ") + "; with --skinning " +
         std::string(skinning_name(SkinningModel::kDualQuaternion)) + ": " +
         method_list(SkinningModel::kDualQuaternion, ", ", " or ");
}

NormalMethod method_for_skinning(std::string_view name, std::string_view what,
                                 SkinningModel skinning) {
  const SkinningModel other = skinning == SkinningModel::kLinearBlend
                                  ? SkinningModel::kDualQuaternion
                                  : SkinningModel::kLinearBlend;
  const std::string option(what), value(name);
  const std::optional<NormalMethod> method = parse_method(name);
  if (method && skinning_has_method(skinning, *method)) return *method;
  if (method && skinning_has_method(other, *method))
    throw InputError(option + " " + value + ": a " + std::string(skinning_description(other)) +
                     " method (--skinning " + std::string(skinning_name(other)) +
                     "); under --skinning " + std::string(skinning_name(skinning)) +
                     " the methods are " + method_list(skinning));
  throw InputError(option + " " + value + ": unknown method (one of " + method_list(skinning) +
                   "; with --skinning " + std::string(skinning_name(other)) + ": " +
                   method_list(other) + ")");
}

}  // namespace skinray
