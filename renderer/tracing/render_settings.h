// Everything that controls a render besides the character and the pose: image size, samples,
// camera framing, light strengths, Phong coefficients, background, error scale. (How many
// threads a process uses and how much memory it may take are the command's, not an image's.)
// The command-line options for it are in renderer/cli/render_options.h.
#pragma once

#include <glm/glm.hpp>

#include "renderer/tracing/material_model.h"
#include "renderer/tracing/tone_curve.h"
#include "scenes/camera.h"
#include "skinning/normal_map.h"

namespace skinray {

// I = ka C + sum_l vis_l Lc_l (kd' C max(0, N.L) + ks' max(0, R.V)^s)  (skinning/README.md,
// "Shading"), then the tone curve.
struct ShadingSettings {
  float ambient = 0.10f;    // ka
  float diffuse = 0.70f;    // kd
  float specular = 1.00f;   // ks
  float shininess = 20.0f;  // s
  // kUniform: kd' = kd, ks' = ks white, s for every part; kGltf: from each part's material
  // (material_model.h), kd, ks and s the reference of the mapping.
  MaterialModel material = MaterialModel::kUniform;
  // The shaded panels' display curve (tone_curve.h): its white point follows from the lights and
  // the materials (brightest_phong_radiance), the same for every shaded panel.
  ToneCurveKind tone = ToneCurveKind::kShoulder;
  float exposure = 1.0f;
  bool shadows = true;                           // hard shadows by occlusion rays
  glm::vec3 background{0.030f, 0.033f, 0.040f};  // linear RGB
  glm::vec3 default_color{0.60f, 0.60f, 0.62f};  // linear; parts without a material
  // Materials' normal maps perturb the shading normal (skinning/normal_map.h); false: off.
  bool normal_maps = true;
  NormalMapTransform normal_map_transform = NormalMapTransform::kExact;
};

// Strengths of the default key, fill and rim lights (scenes/lights.h), 0 turns one off.
struct LightSettings {
  float key = 1.0f;
  float fill = 1.0f;
  float rim = 1.0f;
};

struct RenderSettings {
  int width = 640, height = 480;  // pixels (for a layout: of each panel)
  int spp = 4;                    // samples per pixel, stratified on a ceil(sqrt) grid
  CameraFraming framing;
  LightSettings lights;
  ShadingSettings shading;
  float error_max_deg = 60.0f;  // error view: the colour map's top
  // Error views: the top from the errors themselves (auto_error_max_deg,
  // renderer/tracing/auto_scale.h) instead of error_max_deg; render_panels and render_turntable
  // honour it.
  bool auto_error_max = false;
  // Error views: the angle between the normal-mapped shading normals (with shading.normal_maps)
  // instead of the interpolated skinned normals.
  bool mapped_errors = false;
  // Difference views (kDiff): the scale -diff_max..diff_max; 0: from the differences themselves
  // (auto_diff_max, renderer/tracing/auto_scale.h).
  float diff_max = 0.0f;
  // width x height from auto_panel_size of the framed bounds, applied by sized_settings
  // (renderer/figures/panel_size.h) in a Study and in render_turntable (the command line without
  // --size); other calls use width x height.
  bool auto_size = false;
};

}  // namespace skinray
