// A generated glTF arm with three animation clips of different strength, for the report's table
// of every animation: a tube along +x of two joints (upper at the origin, lower at x = 1), its
// weights blended over x in [0.6, 1.4], with radial normals; each clip bends the lower joint about
// +z from 0 to its angle at 0.5 s and back to half of it at 1 s.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "tests/scenes/gltf_test_file.h"

namespace skinray::test {

// The clips, by name and bend (degrees): weakest first.
inline const std::vector<std::pair<std::string, double>> kThreeClips = {
    {"nod", 15.0}, {"bend", 55.0}, {"fold", 110.0}};

inline GltfFile three_clip_arm() {
  constexpr int kRings = 33, kAround = 20;
  constexpr double kRadius = 0.22, kPi = 3.14159265358979323846;
  std::vector<float> positions, normals, weights;
  std::vector<uint8_t> joints;
  for (int r = 0; r < kRings; ++r) {
    const double x = 2.0 * r / (kRings - 1);
    const double t = std::clamp((x - 0.6) / 0.8, 0.0, 1.0);
    const double lower = t * t * (3.0 - 2.0 * t);  // smoothstep
    for (int a = 0; a < kAround; ++a) {
      const double phi = 2.0 * kPi * a / kAround;
      positions.insert(positions.end(),
                       {float(x), float(kRadius * std::cos(phi)), float(kRadius * std::sin(phi))});
      normals.insert(normals.end(), {0.0f, float(std::cos(phi)), float(std::sin(phi))});
      joints.insert(joints.end(), {0, 1, 0, 0});
      weights.insert(weights.end(), {float(1.0 - lower), float(lower), 0.0f, 0.0f});
    }
  }
  std::vector<uint16_t> indices;
  for (int r = 0; r + 1 < kRings; ++r)
    for (int a = 0; a < kAround; ++a) {
      const auto at = [](int ring, int around) {
        return static_cast<uint16_t>(ring * kAround + (around % kAround));
      };
      indices.insert(indices.end(), {at(r, a), at(r + 1, a), at(r + 1, a + 1), at(r, a),
                                     at(r + 1, a + 1), at(r, a + 1)});
    }
  GltfFile file;
  nlohmann::json attributes;
  attributes["POSITION"] = file.add_data(positions, kFloat, "VEC3");
  file.accessor(attributes["POSITION"])["min"] = {0.0, -kRadius, -kRadius};
  file.accessor(attributes["POSITION"])["max"] = {2.0, kRadius, kRadius};
  attributes["NORMAL"] = file.add_data(normals, kFloat, "VEC3");
  attributes["JOINTS_0"] = file.add_data(joints, kUnsignedByte, "VEC4");
  attributes["WEIGHTS_0"] = file.add_data(weights, kFloat, "VEC4");
  const int index_accessor = file.add_data(indices, kUnsignedShort, "SCALAR");
  const std::vector<float> inverse_bind = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,  0, 0, 1,
                                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1};
  file.doc["meshes"] = {
      {{"name", "tube"},
       {"primitives", {{{"attributes", attributes}, {"indices", index_accessor}}}}}};
  file.doc["nodes"] = {{{"name", "arm"}, {"mesh", 0}, {"skin", 0}},
                       {{"name", "upper"}, {"children", {2}}},
                       {{"name", "lower"}, {"translation", {1, 0, 0}}}};
  file.doc["skins"] = {
      {{"joints", {1, 2}}, {"inverseBindMatrices", file.add_data(inverse_bind, kFloat, "MAT4")}}};
  const int key_times = file.add_data(std::vector<float>{0.0f, 0.5f, 1.0f}, kFloat, "SCALAR");
  file.accessor(key_times)["min"] = {0.0};
  file.accessor(key_times)["max"] = {1.0};
  nlohmann::json animations = nlohmann::json::array();
  for (const auto& [name, degrees] : kThreeClips) {
    std::vector<float> rotations;
    for (double bend : {0.0, degrees, degrees / 2.0}) {
      const double half = bend * kPi / 360.0;
      rotations.insert(rotations.end(), {0.0f, 0.0f, float(std::sin(half)), float(std::cos(half))});
    }
    animations.push_back(
        {{"name", name},
         {"samplers",
          {{{"input", key_times}, {"output", file.add_data(rotations, kFloat, "VEC4")}}}},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}}}});
  }
  file.doc["animations"] = animations;
  file.doc["scenes"] = {{{"nodes", {0, 1}}}};
  file.doc["scene"] = 0;
  return file;
}

}  // namespace skinray::test
