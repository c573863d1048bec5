// Where a character stands does not change its image: Embree sees positions relative to the
// pose's origin (PosedCharacter::origin) and the camera is framed in the same frame, so the
// built-in arm 1 km (1e5 cm) or 1e6 units from the world origin renders as at the origin, within
// the golden tolerance; and a character that cannot be traced is refused before Embree sees it.
#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <string>

#include "renderer/images/image_compare.h"
#include "renderer/tracing/embree_device.h"
#include "renderer/tracing/frame_renderer.h"
#include "renderer/tracing/ray_scene.h"
#include "scenes/builtin_characters.h"
#include "skinning/animation.h"
#include "skinning/base/input_error.h"
#include "skinning/posing.h"

namespace skinray {
namespace {

// `character` under one more root node translated by `offset` (or scaled by `scale`).
Character moved(Character character, glm::dvec3 offset, double scale = 1.0) {
  const int root = int(character.nodes.size());
  for (Node& node : character.nodes)
    if (node.parent < 0) node.parent = root;
  Node world;
  world.name = "world";
  world.rest.translation = offset;
  world.rest.scale = glm::dvec3(scale);
  character.nodes.push_back(world);
  return character;
}

// The shaded exact image and eq2's error view of the arm at its most bent time, 160x120, 4 spp.
std::array<Image, 2> render_arm(const Character& arm) {
  const PreparedCharacter prepared = prepare_character(arm);
  const double time = *arm.showcase_time;
  const std::array<NormalMethod, 2> methods = {NormalMethod::kExact, NormalMethod::kEq2};
  const PosedCharacter posed = pose_character(prepared, sample_frame_pose(arm, 0, time), methods);
  RenderSettings settings;
  settings.width = 160, settings.height = 120, settings.spp = 4;
  settings.error_max_deg = 20.0f;
  const EmbreeDevice device;
  const RayScene scene(device, prepared, posed);
  const FrameView view = make_frame_view(posed, settings);
  const std::array<PanelSpec, 2> specs = {
      PanelSpec{PanelSpec::Kind::kShaded, NormalMethod::kExact},
      PanelSpec{PanelSpec::Kind::kError, NormalMethod::kEq2, NormalMethod::kExact}};
  RenderedPanels rendered = render_panels(scene, posed, view, settings, specs);
  return {std::move(rendered.panels[0].image), std::move(rendered.panels[1].image)};
}

TEST(FarFromOrigin, TheArmRendersAsAtTheOriginWithinTheGoldenTolerance) {
  const Character arm = make_builtin_character("arm", 32);
  const std::array<Image, 2> at_origin = render_arm(arm);
  for (const glm::dvec3 offset : {glm::dvec3(1e5, 0, 0), glm::dvec3(1e6, -1e6, 1e6)}) {
    const std::array<Image, 2> far = render_arm(moved(arm, offset));
    for (int k = 0; k < 2; ++k) {
      const ImageComparison comparison =
          compare_images(srgb8_values(far[k]), srgb8_values(at_origin[k]), CompareThresholds{});
      EXPECT_TRUE(comparison.passed) << "offset " << offset.x << ", image " << k << ": "
                                     << comparison.summary(CompareThresholds{});
    }
  }
}

TEST(FarFromOrigin, APoseTooLargeToTraceIsRefusedBeforeEmbree) {
  const Character arm = moved(make_builtin_character("arm", 8), glm::dvec3(0.0), 1e15);
  const PreparedCharacter prepared = prepare_character(arm);
  const PosedCharacter posed = pose_character(prepared, sample_frame_pose(arm, 0, 0.0), {});
  const EmbreeDevice device;
  try {
    const RayScene scene(device, prepared, posed);
    FAIL() << "a scene reaching 1e15 units was built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the ray tracer holds"), std::string::npos)
        << e.what();
  }
  // The view too: a camera beyond the limit, or not finite, is refused.
  FrameView view;
  view.camera.position = glm::vec3(2e12f, 0.0f, 0.0f);
  EXPECT_THROW(check_traceable(view, "test"), InputError);
  view.camera.position = glm::vec3(0.0f);
  view.camera.forward = glm::vec3(std::numeric_limits<float>::quiet_NaN());
  EXPECT_THROW(check_traceable(view, "test"), InputError);
}

}  // namespace
}  // namespace skinray
