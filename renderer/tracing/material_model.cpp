#include "renderer/tracing/material_model.h"

#include <string>

#include "skinning/base/input_error.h"

namespace skinray {

std::string_view material_model_name(MaterialModel model) {
  return model == MaterialModel::kUniform ? "uniform" : "gltf";
}

MaterialModel parse_material_model(std::string_view name) {
  for (const MaterialModel model : {MaterialModel::kUniform, MaterialModel::kGltf})
    if (name == material_model_name(model)) return model;
  throw InputError("--material " + std::string(name) + ": expected uniform or gltf");
}

}  // namespace skinray
