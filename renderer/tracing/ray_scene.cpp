#include "renderer/tracing/ray_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "skinning/base/input_error.h"

namespace skinray {

void check_traceable(const Bounds& bounds, const std::string& source, const std::string& what) {
  float reach = 0.0f;
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(bounds.lo[k]) || !std::isfinite(bounds.hi[k]))
      throw InputError(source + ": " + what + " is not finite");
    reach = std::max({reach, std::abs(bounds.lo[k]), std::abs(bounds.hi[k])});
  }
  if (reach > kMaxTraceCoordinate) {
    char text[64];
    std::snprintf(text, sizeof text, "%.3g", double(reach));
    static_assert(kMaxTraceCoordinate == 1e12f, "the message names the limit");
    throw InputError(source + ": " + what + " reaches " + text +
                     " units from the pose's origin, more than the ray tracer holds (1e12): "
                     "check the file's node scales and positions");
  }
}

RayScene::RayScene(const EmbreeDevice& device, const PreparedCharacter& prepared,
                   const PosedCharacter& posed, const RaySceneOptions& options)
    : device_(&device), prepared_(&prepared), options_(options) {
  build(posed);
}

RayScene::~RayScene() {
  for (RTCGeometry geometry : geometries_)
    if (geometry) rtcReleaseGeometry(geometry);
  if (scene_) rtcReleaseScene(scene_);
}

void RayScene::build(const PosedCharacter& posed) {
  check_traceable(posed.bounds, prepared_->character->source, "the posed character");
  origin_ = posed.origin;
  if (posed.parts.size() != prepared_->parts.size())
    throw std::invalid_argument("RayScene: posed character has " +
                                std::to_string(posed.parts.size()) + " parts, prepared " +
                                std::to_string(prepared_->parts.size()));
  for (RTCGeometry geometry : geometries_)
    if (geometry) rtcReleaseGeometry(geometry);
  if (scene_) rtcReleaseScene(scene_);
  geometries_.assign(prepared_->parts.size(), nullptr);
  vertex_buffers_.assign(prepared_->parts.size(), nullptr);
  triangle_count_ = 0;

  const RTCDevice device = device_->get();
  scene_ = rtcNewScene(device);
  rtcSetSceneFlags(scene_, options_.dynamic ? RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(scene_,
                          options_.dynamic ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM);
  for (std::size_t p = 0; p < prepared_->parts.size(); ++p) {
    const PreparedMesh& mesh = prepared_->parts[p];
    if (mesh.triangles.empty() || mesh.vertex_count == 0) continue;
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(
        geometry, options_.dynamic ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_MEDIUM);
    vertex_buffers_[p] = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.vertex_count));
    auto* indices = static_cast<glm::uvec3*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                sizeof(glm::uvec3), mesh.triangles.size()));
    device_->check("creating the geometry buffers");
    std::copy(mesh.triangles.begin(), mesh.triangles.end(), indices);
    geometries_[p] = geometry;
    triangle_count_ += mesh.triangles.size();
  }
  copy_positions(posed);
  for (std::size_t p = 0; p < geometries_.size(); ++p) {
    if (!geometries_[p]) continue;
    rtcCommitGeometry(geometries_[p]);
    rtcAttachGeometryByID(scene_, geometries_[p], static_cast<unsigned>(p));
  }
  rtcCommitScene(scene_);
  device_->check("building the scene");
}

void RayScene::copy_positions(const PosedCharacter& posed) {
  for (std::size_t p = 0; p < geometries_.size(); ++p) {
    if (!geometries_[p]) continue;
    const Vec3Soa& positions = posed.parts[p].positions;
    const std::size_t n = prepared_->parts[p].vertex_count;
    if (positions.size() != n)
      throw std::invalid_argument("RayScene: part " + std::to_string(p) + " has " +
                                  std::to_string(positions.size()) + " posed vertices, expected " +
                                  std::to_string(n));
    float* out = vertex_buffers_[p];
    for (std::size_t i = 0; i < n; ++i) {
      out[3 * i + 0] = positions.x[i];
      out[3 * i + 1] = positions.y[i];
      out[3 * i + 2] = positions.z[i];
    }
  }
  bounds_ = posed.bounds;
}

void RayScene::update(const PosedCharacter& posed, Update how) {
  if (how == Update::kRebuild || !options_.dynamic) {
    build(posed);
    return;
  }
  if (posed.parts.size() != prepared_->parts.size())
    throw std::invalid_argument("RayScene::update: part count changed");
  if (posed.origin != origin_)
    throw std::invalid_argument("RayScene::update: the pose has another origin");
  check_traceable(posed.bounds, prepared_->character->source, "the posed character");
  copy_positions(posed);
  for (RTCGeometry geometry : geometries_) {
    if (!geometry) continue;
    rtcUpdateGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(geometry);
  }
  rtcCommitScene(scene_);
  device_->check("refitting the scene");
}

}  // namespace skinray
