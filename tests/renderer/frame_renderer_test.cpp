// The tracer against closed forms: Phong on an analytic sphere, shadows under an occluder,
// thread-count independence, the error view against per-vertex angles.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "renderer/images/colormap.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/material_model.h"
#include "renderer/tracing/phong.h"
#include "renderer/tracing/ray_scene.h"
#include "test_meshes.h"

namespace skinray {
namespace {

using test::TestScene;

Camera looking_at(glm::vec3 position, glm::vec3 target, float fov, float aspect) {
  Camera camera;
  camera.position = position;
  camera.forward = glm::normalize(target - position);
  camera.right = glm::normalize(glm::cross(camera.forward, glm::vec3(0, 1, 0)));
  camera.up = glm::cross(camera.right, camera.forward);
  camera.vertical_fov_deg = fov;
  camera.aspect = aspect;
  return camera;
}

// The Phong formula of skinning/README.md in double, written out independently of
// renderer/tracing/phong.h.
glm::dvec3 phong_oracle(glm::dvec3 color, glm::dvec3 n, glm::dvec3 v, glm::dvec3 l,
                        glm::dvec3 light_color, const ShadingSettings& s) {
  glm::dvec3 result = double(s.ambient) * color;
  const double n_dot_l = glm::dot(n, l);
  if (n_dot_l > 0.0) {
    const glm::dvec3 r = 2.0 * n_dot_l * n - l;  // reflect(-L, N)
    const double spec = std::pow(std::max(0.0, glm::dot(r, v)), double(s.shininess));
    result += light_color * (double(s.diffuse) * n_dot_l * color + double(s.specular) * spec);
  }
  return result;
}

// The display curve of skinning/README.md ("Shading") in double: the identity up to the knee
// 0.5, then extended Reinhard on the rest, white at `white`.
glm::dvec3 shoulder_oracle(glm::dvec3 x, double white) {
  const double k = 0.5, w = (white - k) / (1.0 - k);
  for (int c = 0; c < 3; ++c)
    if (x[c] > k) {
      const double t = (x[c] - k) / (1.0 - k);
      x[c] = k + (1.0 - k) * t * (1.0 + t / (w * w)) / (1.0 + t);
    }
  return x;
}

TEST(FrameRenderer, SphereMatchesPhongFormulaWithin1Over255) {
  TestScene scene;
  const glm::vec4 color(0.8f, 0.35f, 0.2f, 1.0f);
  test::add_mesh(scene, test::make_sphere(glm::vec3(0.0f), 1.0f, 512, 256), color);
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);

  RenderSettings settings;
  settings.width = settings.height = 96;
  settings.spp = 1;  // the pixel centre
  settings.shading.shadows = true;
  FrameView view;
  view.camera = looking_at({0, 0, 4}, {0, 0, 0}, 35.0f, 1.0f);
  Light light;
  light.direction = glm::normalize(glm::vec3(-1.0f, -0.3f, -0.5f));  // from the right
  light.color = glm::vec3(1.0f, 0.95f, 0.9f);
  view.lights = {light};
  const FrameHits hits = trace_frame(rays, view, settings);
  const Image image = shade_method(hits, rays, scene.posed, view, NormalMethod::kExact, settings);

  int checked = 0, highlights = 0, unlit = 0;
  for (int y = 0; y < settings.height; y += 3)
    for (int x = 0; x < settings.width; x += 3) {
      const glm::dvec3 o(view.camera.position);
      const glm::dvec3 d(
          view.camera.ray_direction((x + 0.5f) / settings.width, (y + 0.5f) / settings.height));
      // |o + t d| = 1
      const double b = glm::dot(o, d), c = glm::dot(o, o) - 1.0, disc = b * b - c;
      glm::dvec3 expected(settings.shading.background);
      if (disc > 0.0) {
        const glm::dvec3 p = o + (-b - std::sqrt(disc)) * d;
        const glm::dvec3 n = glm::normalize(p);
        // Skip the silhouette, where the facets leave the analytic sphere.
        if (glm::dot(n, -d) < 0.2) continue;
        // The white point: 1.25 times ka C + Lc (kd C + ks) at the largest channel, red's
        // 0.1 0.8 + 1 (0.7 0.8 + 1) = 1.64.
        expected =
            shoulder_oracle(phong_oracle(glm::dvec3(color), n, -d, -glm::dvec3(light.direction),
                                         glm::dvec3(light.color), settings.shading),
                            1.25 * 1.64);
        if (glm::dot(n, -glm::dvec3(light.direction)) <= 0.0) ++unlit;
        const glm::dvec3 r =
            2.0 * glm::dot(n, -glm::dvec3(light.direction)) * n + glm::dvec3(light.direction);
        if (std::pow(std::max(0.0, glm::dot(r, -d)), settings.shading.shininess) > 0.5)
          ++highlights;
      } else if (disc > -0.05) {
        continue;  // near the edge
      }
      const glm::vec3 got = linear_to_srgb(image.at(x, y));
      const glm::vec3 want = linear_to_srgb(glm::vec3(expected));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(got[k], want[k], 1.0f / 255.0f) << "pixel " << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 500);
  EXPECT_GT(highlights, 3);  // the check covered the specular peak
  EXPECT_GT(unlit, 3);       // and the ambient-only side
}

// --material gltf against its mapping written out (skinning/README.md, "Shading"), on the sphere
// with one light: `metallic` and `roughness` given as factors, or as factors of 1 times a 1x1
// metallic-roughness texture holding them (B and G).
void expect_gltf_sphere_matches_mapping(double metallic, double roughness, bool by_texture) {
  SCOPED_TRACE("metallic " + std::to_string(metallic) + ", roughness " + std::to_string(roughness) +
               (by_texture ? ", by texture" : ", by factors"));
  TestScene scene;
  const glm::vec4 color(0.8f, 0.35f, 0.2f, 1.0f);
  const int part = test::add_mesh(scene, test::make_sphere(glm::vec3(0.0f), 1.0f, 512, 256), color);
  Material& material = scene.character->materials[scene.character->parts[part].material];
  if (by_texture) {
    // The values as bytes (128: 0.502), read back as the texture holds them.
    Texture texture{.width = 1, .height = 1, .channels = 4};
    texture.pixels = {0, uint8_t(std::lround(roughness * 255.0)),
                      uint8_t(std::lround(metallic * 255.0)), 255};
    scene.character->textures.push_back(texture);
    material.metallic_roughness_texture = int(scene.character->textures.size()) - 1;
    roughness = texture.pixels[1] / 255.0, metallic = texture.pixels[2] / 255.0;
  } else {
    material.metallic_factor = float(metallic), material.roughness_factor = float(roughness);
  }
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);
  RenderSettings settings;
  settings.width = settings.height = 64;
  settings.spp = 1;
  settings.shading.material = MaterialModel::kGltf;
  settings.shading.tone = ToneCurveKind::kNone;  // the tone curve has its own tests
  FrameView view;
  view.camera = looking_at({0, 0, 4}, {0, 0, 0}, 35.0f, 1.0f);
  Light light;
  light.direction = glm::normalize(glm::vec3(-0.3f, -0.2f, -1.0f));  // nearly from the camera
  view.lights = {light};
  const Image image = shade_method(trace_frame(rays, view, settings), rays, scene.posed, view,
                                   NormalMethod::kExact, settings);

  const ShadingSettings& s = settings.shading;
  const double alpha = roughness * roughness;
  const double exponent = std::clamp((2.0 / (alpha * alpha) - 2.0) / 4.0, 1.0, 10000.0);
  const glm::dvec3 c(color);
  const glm::dvec3 ks = double(s.specular) * (exponent + 2.0) / (double(s.shininess) + 2.0) *
                        ((1.0 - metallic) * glm::dvec3(1.0) + metallic * c);
  const double kd = double(s.diffuse) * (1.0 - metallic);
  int checked = 0;
  double peak = 0.0;
  for (int y = 0; y < settings.height; ++y)
    for (int x = 0; x < settings.width; ++x) {
      const glm::dvec3 o(view.camera.position);
      const glm::dvec3 d(
          view.camera.ray_direction((x + 0.5f) / settings.width, (y + 0.5f) / settings.height));
      const double b = glm::dot(o, d), disc = b * b - (glm::dot(o, o) - 1.0);
      if (disc <= 0.0) continue;
      const glm::dvec3 n = glm::normalize(o + (-b - std::sqrt(disc)) * d);
      if (glm::dot(n, -d) < 0.2) continue;  // the silhouette's facets
      const glm::dvec3 l = -glm::dvec3(light.direction);
      glm::dvec3 expected = double(s.ambient) * c;
      const double n_dot_l = glm::dot(n, l);
      if (n_dot_l > 0.0) {
        const double lobe = std::pow(std::max(0.0, glm::dot(2.0 * n_dot_l * n - l, -d)), exponent);
        expected += kd * n_dot_l * c + lobe * ks;
        peak = std::max(peak, lobe);
      }
      const glm::vec3 got = image.at(x, y);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(got[k], expected[k], 2e-3 * std::max(1.0, expected[k]))
            << "pixel " << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(peak, 0.9);  // the highlight's centre was among them
}

TEST(FrameRenderer, GltfMaterialsFollowTheirMetallicRoughnessMapping) {
  expect_gltf_sphere_matches_mapping(1.0, 0.5, false);  // a metal: tinted, no diffuse, s = 7.5
  expect_gltf_sphere_matches_mapping(0.0, 0.3, false);  // a dielectric: white, s about 61
  expect_gltf_sphere_matches_mapping(0.0, 1.0, false);  // rough: s = 1, ks 3/22
  expect_gltf_sphere_matches_mapping(1.0, 0.5, true);   // the same through the texture
}

TEST(FrameRenderer, OccludedPointIsDarkAndOpenPointIsLit) {
  TestScene scene;
  const glm::vec4 color(0.5f, 0.6f, 0.7f, 1.0f);
  const int ground = test::add_mesh(scene, test::make_quad_y(0.0f, -4, 4, -4, 4), color);
  test::add_mesh(scene, test::make_quad_y(1.0f, -0.5f, 0.5f, -0.5f, 0.5f), color);
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);

  RenderSettings settings;
  settings.width = 120, settings.height = 90, settings.spp = 1;
  settings.shading.tone = ToneCurveKind::kNone;  // Phong's values (the curve: tone_curve_test)
  FrameView view;
  view.camera = looking_at({0, 5, 5}, {0, 0, 0}, 50.0f, 120.0f / 90.0f);
  Light sun;
  sun.direction = glm::vec3(0, -1, 0);
  view.lights = {sun};
  const FrameHits hits = trace_frame(rays, view, settings);
  const Image image = shade_method(hits, rays, scene.posed, view, NormalMethod::kExact, settings);

  auto pixel_of = [&](glm::vec3 p) {
    const glm::vec2 q = test::project(view.camera, p, settings.width, settings.height);
    return glm::ivec2(int(q.x), int(q.y));
  };
  const ShadingSettings& s = settings.shading;
  const glm::vec3 c(color);
  // Straight under the occluder (and visible past its edge from this camera).
  const glm::ivec2 shadowed = pixel_of({0.0f, 0.0f, 0.0f});
  const std::size_t i_shadowed = std::size_t(shadowed.y * settings.width + shadowed.x);
  ASSERT_EQ(hits.part[i_shadowed], ground);
  EXPECT_EQ(hits.visible[i_shadowed] & 1u, 0u);
  const glm::vec3 dark = image.at(shadowed.x, shadowed.y);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(dark[k], s.ambient * c[k], 1e-5f);

  const glm::ivec2 open = pixel_of({2.0f, 0.0f, 1.0f});
  const std::size_t i_open = std::size_t(open.y * settings.width + open.x);
  ASSERT_EQ(hits.part[i_open], ground);
  EXPECT_EQ(hits.visible[i_open] & 1u, 1u);
  const glm::vec3 lit = image.at(open.x, open.y);
  for (int k = 0; k < 3; ++k) EXPECT_GE(lit[k], (s.ambient + s.diffuse) * c[k] - 1e-5f);

  // Without shadow rays the same point is lit.
  settings.shading.shadows = false;
  const FrameHits unshadowed = trace_frame(rays, view, settings);
  EXPECT_EQ(unshadowed.visible[i_shadowed] & 1u, 1u);
  EXPECT_EQ(unshadowed.shadow_rays, 0u);
  EXPECT_GT(hits.shadow_rays, 0u);
}

TEST(FrameRenderer, SameImageWithOneAndTwoThreads) {
  TestScene scene;
  test::add_mesh(scene, test::make_sphere(glm::vec3(0.0f, 1.0f, 0.0f), 1.0f, 64, 32),
                 glm::vec4(0.9f, 0.8f, 0.7f, 1.0f));
  test::add_mesh(scene, test::make_quad_y(0.0f, -3, 3, -3, 3), glm::vec4(0.4f, 0.5f, 0.4f, 1));
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);
  RenderSettings settings;
  settings.width = 101, settings.height = 77, settings.spp = 5;  // odd sizes: partial tiles
  const FrameView view = make_frame_view(scene.posed, settings);
  // Threads are capped as the skinray command caps them (renderer/parallel.h).
  Image one, two;
  {
    const tbb::global_control cap(tbb::global_control::max_allowed_parallelism, 1);
    one = render_method(rays, scene.posed, view, NormalMethod::kExact, settings);
  }
  {
    const tbb::global_control cap(tbb::global_control::max_allowed_parallelism, 2);
    two = render_method(rays, scene.posed, view, NormalMethod::kExact, settings);
  }
  ASSERT_EQ(one.pixels.size(), two.pixels.size());
  EXPECT_EQ(std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * 12), 0);
  // And the samples are really jittered: more spp changes the edges.
  settings.spp = 4;
  const Image four = render_method(rays, scene.posed, view, NormalMethod::kExact, settings);
  EXPECT_NE(std::memcmp(one.pixels.data(), four.pixels.data(), one.pixels.size() * 12), 0);
}

// Rotates n about `axis` by `degrees`.
glm::vec3 rotated(glm::vec3 n, glm::vec3 axis, float degrees) {
  const float a = glm::radians(degrees);
  axis = glm::normalize(axis);
  return n * std::cos(a) + glm::cross(axis, n) * std::sin(a) +
         axis * glm::dot(axis, n) * (1.0f - std::cos(a));
}

TEST(FrameRenderer, ErrorViewAgreesWithVertexAngles) {
  TestScene scene;
  const test::MeshData sphere = test::make_sphere(glm::vec3(0.0f), 1.0f, 96, 48);
  const int part = test::add_mesh(scene, sphere, glm::vec4(1.0f));
  // "eq2" normals tilted by up to 40 degrees, most where the sphere faces the camera (+Z).
  std::vector<glm::vec3> tilted;
  std::vector<double> vertex_deg;
  for (const glm::vec3& n : sphere.normals) {
    const float degrees = 40.0f * std::max(0.0f, n.z) * std::max(0.0f, n.z);
    tilted.push_back(rotated(n, glm::vec3(1.0f, 0.3f, 0.0f), degrees));
    vertex_deg.push_back(glm::degrees(std::atan2(double(glm::length(glm::cross(tilted.back(), n))),
                                                 double(glm::dot(tilted.back(), n)))));
  }
  scene.set_normals(part, NormalMethod::kEq2, tilted);
  const double vertex_max = *std::max_element(vertex_deg.begin(), vertex_deg.end());

  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);
  RenderSettings settings;
  settings.width = settings.height = 80;
  settings.spp = 4;
  FrameView view;
  view.camera = looking_at({0, 0, 4}, {0, 0, 0}, 35.0f, 1.0f);
  const FrameHits hits = trace_frame(rays, view, settings);
  const ErrorView error =
      shade_error(hits, rays, scene.posed, NormalMethod::kEq2, settings, NormalMethod::kExact);

  // Per sample: the angle of the interpolated normals stays within the corners' range, up to
  // what normalizing an interpolation can add on a triangle this small.
  double sample_max = 0.0, sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < hits.sample_count(); ++i) {
    if (hits.part[i] < 0) continue;
    const glm::uvec3 c = scene.prepared.parts[part].triangles[hits.triangle[i]];
    const double corner_max = std::max({vertex_deg[c.x], vertex_deg[c.y], vertex_deg[c.z]});
    const double angle =
        sample_error_deg(hits, rays, scene.posed, i, NormalMethod::kEq2, NormalMethod::kExact);
    EXPECT_LE(angle, corner_max + 0.05) << "sample " << i;
    sample_max = std::max(sample_max, angle);
    sum += angle;
    ++count;
  }
  EXPECT_NEAR(error.max_deg, sample_max, 1e-3);
  EXPECT_NEAR(error.mean_deg, sum / double(count), 1e-3);
  EXPECT_LE(error.max_deg, vertex_max + 0.05);
  EXPECT_GE(error.max_deg, 0.95 * vertex_max);  // the front vertex is in view
  // The centre pixel shows the colour map at its angle (all 4 samples hit).
  const Colormap colormap;
  const float centre = error.pixel_deg[40 * 80 + 40];
  EXPECT_NEAR(centre, 40.0, 1.0);
  const glm::vec3 expected = colormap(centre / settings.error_max_deg);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(error.image.at(40, 40)[k], expected[k], 0.01f);
  // Background pixels have no error value.
  EXPECT_TRUE(std::isnan(error.pixel_deg[0]));
}

TEST(FrameRenderer, RefitFollowsNewPositions) {
  TestScene scene;
  const int part = test::add_mesh(scene, test::make_quad_y(0.0f, -1, 1, -1, 1), glm::vec4(1));
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed, RaySceneOptions{.dynamic = true});
  RTCRayHit ray{};
  auto hit_distance = [&] {
    ray.ray.org_x = 0.25f, ray.ray.org_y = 5.0f, ray.ray.org_z = 0.25f;
    ray.ray.dir_x = 0, ray.ray.dir_y = -1, ray.ray.dir_z = 0;
    ray.ray.tnear = 0, ray.ray.tfar = INFINITY, ray.ray.mask = ~0u;
    ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(rays.get(), &context, &ray);
    return ray.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0f : ray.ray.tfar;
  };
  EXPECT_NEAR(hit_distance(), 5.0f, 1e-5f);
  for (float& y : scene.posed.parts[part].positions.y) y = 2.0f;
  scene.update_bounds();
  rays.update(scene.posed);
  EXPECT_NEAR(hit_distance(), 3.0f, 1e-5f);
  for (float& y : scene.posed.parts[part].positions.y) y = -1.0f;
  rays.update(scene.posed, RayScene::Update::kRebuild);
  EXPECT_NEAR(hit_distance(), 6.0f, 1e-5f);
  // A different vertex count is not an update.
  PosedCharacter wrong = scene.posed;
  wrong.parts[part].positions.resize(3);
  EXPECT_THROW(rays.update(wrong), std::invalid_argument);
}

// The base colour texture sampled at the hit's uv moved by `transform` (KHR_texture_transform,
// written out below in double).
void expect_texture_sampled_bilinearly(const UvTransform& transform) {
  SCOPED_TRACE("offset " + std::to_string(transform.offset.x) + ", rotation " +
               std::to_string(transform.rotation));
  TestScene scene;
  const int part = test::add_mesh(scene, test::make_quad_y(0.0f, -1, 1, -1, 1),
                                  glm::vec4(0.5f, 1.0f, 1.0f, 1.0f));
  Texture texture;
  texture.width = 3, texture.height = 2, texture.channels = 3;
  texture.pixels = {200, 100, 50, 10, 20, 30, 255, 255, 255, 0, 0, 0, 90, 180, 240, 128, 64, 32};
  scene.character->textures.push_back(texture);
  Material& material = scene.character->materials[scene.character->parts[part].material];
  material.base_color_texture = 0;
  material.base_color_transform = transform;
  EmbreeDevice device;
  RayScene rays(device, scene.prepared, scene.posed);
  RenderSettings settings;
  settings.shading.tone = ToneCurveKind::kNone;  // ka C itself (the curve: tone_curve_test)
  settings.width = settings.height = 48, settings.spp = 1;
  settings.shading.ambient = 1.0f;  // no lights: the image is ka * C
  FrameView view;
  view.camera = looking_at({0.1f, 2.5f, 0.2f}, {0, 0, 0}, 60.0f, 1.0f);
  const FrameHits hits = trace_frame(rays, view, settings);
  const Image image = shade_method(hits, rays, scene.posed, view, NormalMethod::kExact, settings);

  // Oracle: the uv of the analytic hit on the plane y = 0 (quad uv = ((x+1)/2, (z+1)/2)),
  // bilinear over texel centres with repeat wrapping, texels decoded from sRGB first.
  auto texel = [&](int x, int y) {
    x = (x % 3 + 3) % 3, y = (y % 2 + 2) % 2;
    const uint8_t* p = &texture.pixels[(y * 3 + x) * 3];
    return glm::dvec3(srgb_to_linear(p[0] / 255.0f), srgb_to_linear(p[1] / 255.0f),
                      srgb_to_linear(p[2] / 255.0f));
  };
  int checked = 0;
  for (int y = 0; y < 48; y += 5)
    for (int x = 0; x < 48; x += 5) {
      const glm::dvec3 o(view.camera.position);
      const glm::dvec3 d(view.camera.ray_direction((x + 0.5f) / 48.0f, (y + 0.5f) / 48.0f));
      const glm::dvec3 p = o + (-o.y / d.y) * d;
      if (std::abs(p.x) > 0.98 || std::abs(p.z) > 0.98) continue;
      // uv' = T R S uv, R = [cos, sin; -sin, cos] (the extension's matrix, by rows).
      const double su = transform.scale.x * (p.x + 1) / 2, sv = transform.scale.y * (p.z + 1) / 2;
      const double c = std::cos(double(transform.rotation)),
                   n = std::sin(double(transform.rotation));
      const double u = c * su + n * sv + transform.offset.x,
                   v = -n * su + c * sv + transform.offset.y;
      const double fx = u * 3 - 0.5, fy = v * 2 - 0.5;
      const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
      const double ax = fx - x0, ay = fy - y0;
      const glm::dvec3 expected =
          glm::dvec3(0.5, 1, 1) *
          ((1 - ay) * ((1 - ax) * texel(x0, y0) + ax * texel(x0 + 1, y0)) +
           ay * ((1 - ax) * texel(x0, y0 + 1) + ax * texel(x0 + 1, y0 + 1)));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(image.at(x, y)[k], expected[k], 1e-4) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 40);
}

TEST(FrameRenderer, TextureIsSampledBilinearlyAndSrgbDecoded) {
  expect_texture_sampled_bilinearly({});
}

TEST(FrameRenderer, TheTextureTransformMovesTheCoordinatesAsTheExtensionWrites) {
  expect_texture_sampled_bilinearly(
      {.offset = {0.3f, -0.2f}, .rotation = 0.7f, .scale = {1.5f, 0.8f}});
}

TEST(FrameRenderer, ABackFaceIsShadedWithItsNormalsFlipped) {
  // A quad facing +Y (by winding and normals) seen from below and lit from below: shaded as the
  // same quad turned over (winding and normals reversed), i.e. with normal -Y.
  test::MeshData up = test::make_quad_y(0.0f, -1.0f, 1.0f, -1.0f, 1.0f);
  test::MeshData down = up;
  for (glm::uvec3& t : down.triangles) std::swap(t.y, t.z);
  for (glm::vec3& n : down.normals) n = -n;
  RenderSettings settings;
  settings.width = settings.height = 48;
  settings.spp = 2;
  FrameView view;
  view.camera = looking_at({0.3f, -3.0f, 0.2f}, {0, 0, 0}, 40.0f, 1.0f);
  Light light;
  light.direction = glm::normalize(glm::vec3(0.2f, 1.0f, 0.1f));  // travelling up
  view.lights = {light};
  std::vector<Image> images;
  for (const test::MeshData* mesh : {&up, &down}) {
    TestScene scene;
    test::add_mesh(scene, *mesh, glm::vec4(0.7f, 0.6f, 0.5f, 1.0f));
    EmbreeDevice device;
    const RayScene rays(device, scene.prepared, scene.posed);
    images.push_back(render_method(rays, scene.posed, view, NormalMethod::kExact, settings));
  }
  const Image& back = images[0];
  const Image& front = images[1];
  int lit = 0;
  for (std::size_t i = 0; i < back.pixels.size(); ++i) {
    EXPECT_EQ(back.pixels[i], front.pixels[i]) << "pixel " << i;
    lit += back.pixels[i].x > 0.3f;
  }
  EXPECT_GT(lit, 200) << "the quad is lit from the side the camera sees";
}

TEST(RenderPanels, TileByTileEqualsTheWholeFrameTracedAtOnce) {
  // The literal implementation: every sample of the frame traced, then each panel shaded.
  TestScene scene;
  test::add_mesh(scene, test::make_sphere(glm::vec3(0.0f), 1.0f, 64, 32),
                 glm::vec4(0.8f, 0.4f, 0.3f, 1.0f));
  std::vector<glm::vec3> tilted = test::make_sphere(glm::vec3(0.0f), 1.0f, 64, 32).normals;
  for (glm::vec3& n : tilted) n = glm::normalize(n + glm::vec3(0.3f, 0.0f, 0.0f));
  scene.set_normals(0, NormalMethod::kEq2, tilted);
  EmbreeDevice device;
  const RayScene rays(device, scene.prepared, scene.posed);
  RenderSettings settings;
  settings.width = 75, settings.height = 41;  // not a multiple of any tile
  settings.spp = 9;
  const FrameView view = make_frame_view(scene.posed, settings);
  const std::vector<PanelSpec> specs = {
      {PanelSpec::Kind::kShaded, NormalMethod::kExact},
      {PanelSpec::Kind::kShaded, NormalMethod::kEq2},
      {PanelSpec::Kind::kError, NormalMethod::kEq2, NormalMethod::kExact}};
  for (int threads : {1, 2}) {
    const tbb::global_control cap(tbb::global_control::max_allowed_parallelism, threads);
    const RenderedPanels panels = render_panels(rays, scene.posed, view, settings, specs);
    const FrameHits hits = trace_frame(rays, view, settings);
    EXPECT_EQ(panels.panels[0].image.pixels,
              shade_method(hits, rays, scene.posed, view, NormalMethod::kExact, settings).pixels);
    EXPECT_EQ(panels.panels[1].image.pixels,
              shade_method(hits, rays, scene.posed, view, NormalMethod::kEq2, settings).pixels);
    const ErrorView error = shade_error(hits, rays, scene.posed, NormalMethod::kEq2, settings);
    EXPECT_EQ(panels.panels[2].image.pixels, error.image.pixels);
    EXPECT_EQ(panels.panels[2].max_deg, error.max_deg);
    EXPECT_NEAR(panels.panels[2].mean_deg, error.mean_deg, 1e-12 * error.mean_deg);
    EXPECT_GT(error.mean_deg, 1.0);
  }
}

TEST(RenderPanels, WorkingMemoryIsATilePerThreadWhateverTheImage) {
  RenderSettings settings;
  settings.width = settings.height = 16384;
  for (int spp : {1, 4, 64, 256, 1024}) {
    settings.spp = spp;
    // At most 2^14 samples of 46 bytes per worker: 736 KiB, so 1024 threads stay under 1 GB.
    const std::size_t pixels = std::size_t(settings.width) * settings.height;
    EXPECT_LE(render_working_bytes(settings, pixels, 1), (std::size_t{1} << 14) * 46) << spp;
    EXPECT_LT(render_working_bytes(settings, pixels, 1024), std::size_t{1} << 30) << spp;
  }
}

}  // namespace
}  // namespace skinray
