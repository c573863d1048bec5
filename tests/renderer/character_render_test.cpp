// The tracer on real characters (built-ins, and the shared models when present): the error
// view against the per-vertex angles of skinning/, and visible highlights under the defaults.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "skinning/angle_error.h"
#include "skinning/animation.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;

struct Posed {
  Character character;
  PreparedCharacter prepared;
  PosedCharacter posed;
};

std::unique_ptr<Posed> pose_showcase(Character character) {
  auto p = std::make_unique<Posed>();
  p->character = std::move(character);
  p->prepared = prepare_character(p->character);
  const int animation = p->character.animations.empty() ? -1 : 0;
  const double time = animation < 0                ? 0.0
                      : p->character.showcase_time ? *p->character.showcase_time
                                                   : most_bent_time(p->character, animation);
  p->posed = pose_character(p->prepared, sample_frame_pose(p->character, animation, time),
                            kLinearBlendMethods);
  return p;
}

std::vector<fs::path> shared_models() {
  std::vector<fs::path> models;
  const fs::path folder(SKINRAY_SHARED_MODELS);
  for (const char* name : {"CesiumMan.glb", "Fox.glb", "RiggedSimple.glb", "RiggedFigure.glb",
                           "RobotExpressive.glb", "RecursiveSkeletons.glb", "SimpleSkin.gltf"})
    if (fs::exists(folder / name)) models.push_back(folder / name);
  return models;
}

// Per hit sample, the error-view angle stays within what interpolating the triangle's three
// corners allows (vertex statistics are over exactly those per-vertex angles); the image maximum
// then agrees with the vertex maximum.
void expect_error_view_within_vertex_angles(const Posed& p, const std::string& what) {
  EmbreeDevice device;
  const RayScene scene(device, p.prepared, p.posed);
  RenderSettings settings;
  settings.width = 160, settings.height = 120, settings.spp = 2;
  const FrameView view = make_frame_view(p.posed, settings);
  const FrameHits hits = trace_frame(scene, view, settings);
  const CharacterErrorStats stats = character_error_stats(p.prepared, p.posed, kLinearBlendMethods);
  for (NormalMethod method : {NormalMethod::kEq2, NormalMethod::kEq3, NormalMethod::kBlended}) {
    const ErrorView error = shade_error(hits, scene, p.posed, method, settings);
    const int m = method_index(method), e = method_index(NormalMethod::kExact);
    std::size_t violations = 0, hit_samples = 0;
    for (std::size_t i = 0; i < hits.sample_count(); ++i) {
      if (hits.part[i] < 0) continue;
      ++hit_samples;
      const PosedPart& part = p.posed.parts[hits.part[i]];
      const glm::uvec3 c = p.prepared.parts[hits.part[i]].triangles[hits.triangle[i]];
      // a = sum w_k a_k, b = sum w_k b_k (unit corner normals, angle theta_k apart):
      // |a - b| <= sum w_k 2 sin(theta_k / 2) and sin(angle(a, b)) <= |a - b| / min(|a|, |b|).
      const float u = hits.u[i], v = hits.v[i];
      const double w[3] = {1.0 - u - v, u, v};
      const unsigned corner[3] = {c.x, c.y, c.z};
      glm::dvec3 a(0.0), b(0.0);
      double chord = 0.0;
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 ak = glm::normalize(glm::dvec3(part.normals[m][corner[k]]));
        const glm::dvec3 bk = glm::normalize(glm::dvec3(part.normals[e][corner[k]]));
        a += w[k] * ak, b += w[k] * bk;
        chord += w[k] * glm::length(ak - bk);
      }
      const double ratio = chord / std::min(glm::length(a), glm::length(b));
      const double corner_max = ratio >= 1.0 ? 180.0 : glm::degrees(std::asin(ratio));
      const double angle = sample_error_deg(hits, scene, p.posed, i, method, NormalMethod::kExact);
      if (angle > corner_max + 0.01) {
        if (violations++ < 3)
          ADD_FAILURE() << what << " " << method_name(method) << ": sample " << i << " part "
                        << hits.part[i] << " triangle " << hits.triangle[i] << " angle " << angle
                        << " corners max " << corner_max;
      }
    }
    ASSERT_GT(hit_samples, 500u) << what << ": the character is not in view";
    EXPECT_EQ(violations, 0u) << what << " " << method_name(method);
    EXPECT_LE(error.max_deg, stats.vs_exact[m].max_deg * 1.02 + 1.0)
        << what << " " << method_name(method);
  }
}

TEST(CharacterRender, ErrorViewWithinVertexAnglesOnBuiltins) {
  for (const std::string& name : builtin_character_names())
    expect_error_view_within_vertex_angles(*pose_showcase(make_builtin_character(name)), name);
}

TEST(CharacterRender, ErrorViewWithinVertexAnglesOnSharedModels) {
  const std::vector<fs::path> models = shared_models();
  if (models.empty()) GTEST_SKIP() << "no shared models at " << SKINRAY_SHARED_MODELS;
  for (const fs::path& model : models)
    expect_error_view_within_vertex_angles(*pose_showcase(load_gltf(model)),
                                           model.filename().string());
}

// The defaults must show highlights: the specular term adds at least 0.2 (linear, the
// brightest channel) on at least `share` of the character's pixels.
void expect_visible_highlights(const Posed& p, const std::string& what, double share = 0.01) {
  EmbreeDevice device;
  const RayScene scene(device, p.prepared, p.posed);
  RenderSettings settings;
  settings.width = 160, settings.height = 120, settings.spp = 1;
  const FrameView view = make_frame_view(p.posed, settings);
  const FrameHits hits = trace_frame(scene, view, settings);
  const Image shaded = shade_method(hits, scene, p.posed, view, NormalMethod::kExact, settings);
  RenderSettings matte = settings;
  matte.shading.specular = 0.0f;
  const Image diffuse = shade_method(hits, scene, p.posed, view, NormalMethod::kExact, matte);
  std::size_t covered = 0, highlighted = 0;
  for (std::size_t i = 0; i < shaded.pixels.size(); ++i) {
    if (hits.part[i] < 0) continue;
    ++covered;
    const glm::vec3 d = shaded.pixels[i] - diffuse.pixels[i];
    if (std::max({d.x, d.y, d.z}) > 0.2f) ++highlighted;
  }
  ASSERT_GT(covered, 200u) << what;
  EXPECT_GT(double(highlighted), share * double(covered))
      << what << ": " << highlighted << " highlight pixels of " << covered;
}

TEST(CharacterRender, DefaultLightsShowHighlightsOnBuiltins) {
  for (const std::string& name : builtin_character_names())
    expect_visible_highlights(*pose_showcase(make_builtin_character(name)), name);
}

TEST(CharacterRender, DefaultLightsShowHighlightsOnSharedModels) {
  const std::vector<fs::path> models = shared_models();
  if (models.empty()) GTEST_SKIP() << "no shared models at " << SKINRAY_SHARED_MODELS;
  for (const fs::path& model : models) {
    const std::string name = model.filename().string();
    // SimpleSkin is one flat sheet seen obliquely: no direction mirrors a light into the camera,
    // so Phong has no highlight to show there. RiggedFigure is made of flat boxes: few faces
    // catch the lobe.
    if (name == "SimpleSkin.gltf") continue;
    expect_visible_highlights(*pose_showcase(load_gltf(model)), name,
                              name == "RiggedFigure.glb" ? 0.005 : 0.01);
  }
}

}  // namespace
}  // namespace skinray
