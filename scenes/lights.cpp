#include "scenes/lights.h"

namespace skinray {

std::vector<Light> default_lights(const Camera& camera, glm::vec3 lo, glm::vec3 hi) {
  // Each light is given by where it comes from in camera axes (right, up, towards camera).
  auto from = [&](float right, float up, float back) {
    return -glm::normalize(right * camera.right + up * camera.up - back * camera.forward);
  };
  // Key: a point light on the camera's side, a little to the left, nearly level with the box
  // centre. Limbs are mostly upright, and a level light mirrors into a slightly raised camera on
  // an upright cylinder; being a point light it also puts a highlight on flat faces that face
  // the camera. Highlights are where the methods differ most.
  glm::vec3 level(camera.forward.x, 0.0f, camera.forward.z);
  level = glm::length(level) > 1e-3f ? glm::normalize(level) : camera.forward;
  const glm::vec3 level_right = glm::normalize(glm::cross(level, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 center = 0.5f * (lo + hi);
  const float distance = glm::length(camera.position - center);
  Light key;
  key.kind = Light::Kind::kPoint;
  key.position = center - distance * glm::normalize(level + 0.35f * level_right -
                                                    glm::vec3(0.0f, 0.12f, 0.0f));
  key.direction = glm::normalize(center - key.position);
  key.color = glm::vec3(0.95f, 0.92f, 0.86f);
  Light fill;  // low on the other side, soft and shadowless, so shadows are not black
  fill.direction = from(0.8f, -0.1f, 0.6f);
  fill.color = glm::vec3(0.22f, 0.25f, 0.30f);
  fill.casts_shadows = false;
  Light rim;  // behind and above: bright edges along the silhouette
  rim.direction = from(0.5f, 0.7f, -1.0f);
  rim.color = glm::vec3(0.75f, 0.78f, 0.85f);
  return {key, fill, rim};
}

}  // namespace skinray
