#include "renderer/cli/method_help.h"

#include <algorithm>
#include <vector>

#include "skinning/normal_methods.h"

namespace skinray::cli {

namespace {

// The model's methods a comparison may add: neither exact nor already compared.
std::vector<NormalMethod> addable(SkinningModel skinning) {
  const std::vector<NormalMethod> compared = default_compared_methods(skinning);
  std::vector<NormalMethod> methods;
  for (NormalMethod m : skinning_methods(skinning))
    if (m != NormalMethod::kExact &&
        std::find(compared.begin(), compared.end(), m) == compared.end())
      methods.push_back(m);
  return methods;
}

std::string name(SkinningModel skinning) {
  return std::string(skinning_name(skinning));
}

}  // namespace

std::string app_description() {
  std::string text =
      "skinray: ray-traced comparison of skinned-normal methods (Merry, Marais, Gain 2006).\n";
  for (SkinningModel skinning : kAllSkinnings)
    text += "--skinning " + name(skinning) + " (" + std::string(skinning_description(skinning)) +
            "):\n" + method_table_text(skinning);
  text.pop_back();  // CLI11 adds the line break
  return text;
}

std::string compared_list() {
  std::string text;
  for (SkinningModel skinning : kAllSkinnings)
    text += (text.empty() ? "" : " or ") +
            join_method_names(default_compared_methods(skinning), ", ", " and ") + " (" +
            name(skinning) + ")";
  return text;
}

std::string addable_list() {
  std::string text;
  for (SkinningModel skinning : kAllSkinnings)
    text += (text.empty() ? "" : "; ") + join_method_names(addable(skinning)) + " (" +
            name(skinning) + ")";
  return text;
}

std::string engine_methods_text() {
  std::string text;
  for (SkinningModel skinning : kAllSkinnings)
    text += (text.empty() ? "" : ", ") + name(skinning) + " " +
            std::string(method_name(engine_method(skinning)));
  return text;
}

std::string all_methods_text() {
  std::string text;
  for (SkinningModel skinning : kAllSkinnings)
    text += (text.empty() ? "" : "; ") + name(skinning) + ": " + method_list(skinning);
  return text;
}

std::string first_compared_text() {
  std::string text;
  for (SkinningModel skinning : kAllSkinnings)
    text += (text.empty() ? "" : "; with --skinning " + name(skinning) + " ") +
            std::string(method_name(default_compared_methods(skinning).front()));
  return text;
}

std::string compare_command_help() {
  const std::vector<NormalMethod> paper = default_compared_methods(SkinningModel::kLinearBlend);
  std::string panels = "(a) exact";
  char letter = 'b';
  for (NormalMethod m : paper)
    panels += std::string(", (") + letter++ + ") " + std::string(method_name(m));
  std::string errors;
  for (std::size_t i = 0; i < paper.size(); ++i) errors += std::string("(") + letter++ + ")";
  return "Comparison still: " + panels + ", " + errors +
         " their angle error to exact, with\nthe statistics as JSON beside the image (same name, "
         ".json); under them the same panels\nas close-ups of one joint (--focus). --skinning "
         "dqs: exact against " +
         join_method_names(default_compared_methods(SkinningModel::kDualQuaternion), ", ",
                           " and ") +
         ".\n--skinning lbs,dqs: one row per skinning (its exact, its engine method:\n" +
         engine_methods_text() + ", and that method's error), no close-ups";
}

}  // namespace skinray::cli
