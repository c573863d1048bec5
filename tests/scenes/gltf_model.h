// The test characters the loader tests write: a two-bone skinned quad under a two-level joint
// hierarchy with non-identity transforms, plus a rigid triangle parented to the first joint.
//
//   node 0: skinned mesh 0, skin 0, translation (5,5,5) (glTF says: ignored)
//   node 1: joint 0, translation (1,0,0), rotation 90 degrees about +z; children 2, 3
//   node 2: joint 1, translation (0,1,0), scale 2
//   node 3: rigid mesh 1, translation (0,0,2)
//   skin 0: joints [1, 2], inverse bind matrices T(-1,0,0), T(-1,-1,0)
#pragma once

#include <cmath>
#include <vector>

#include "tests/scenes/gltf_test_file.h"

namespace skinray::test {

struct ModelSpec {
  int joint_type = kUnsignedByte;
  int weight_type = kFloat;
  bool indexed = true;
  bool second_influence_set = false;  // JOINTS_1/WEIGHTS_1
};

// Rest positions of mesh 0 and their influences (joint, weight) as real numbers.
inline const std::vector<float> kQuadPositions = {1, 0, 0, 1, 1.5f, 0, 2, 0, 0, 1, 2, 0};
inline const std::vector<int> kQuadJoints = {0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
inline const std::vector<double> kQuadWeights = {1, 0, 0, 0, 0.5, 0.5, 0, 0,
                                                 1, 0, 0, 0, 1,   0,   0, 0};
inline const std::vector<uint16_t> kQuadIndices = {0, 1, 2, 2, 1, 3};

template <typename T>
std::vector<T> convert_joints(const std::vector<int>& joints) {
  return std::vector<T>(joints.begin(), joints.end());
}

// Weights in the file's component type; integer types are normalized (rounded).
inline int add_weights(GltfFile& file, const std::vector<double>& weights, int type) {
  if (type == kFloat)
    return file.add_data(std::vector<float>(weights.begin(), weights.end()), kFloat, "VEC4");
  if (type == kUnsignedByte) {
    std::vector<uint8_t> raw;
    for (double w : weights) raw.push_back(static_cast<uint8_t>(std::lround(w * 255)));
    return file.add_data(raw, kUnsignedByte, "VEC4", true);
  }
  std::vector<uint16_t> raw;
  for (double w : weights) raw.push_back(static_cast<uint16_t>(std::lround(w * 65535)));
  return file.add_data(raw, kUnsignedShort, "VEC4", true);
}

inline int add_joints(GltfFile& file, const std::vector<int>& joints, int type) {
  return type == kUnsignedByte
             ? file.add_data(convert_joints<uint8_t>(joints), kUnsignedByte, "VEC4")
             : file.add_data(convert_joints<uint16_t>(joints), kUnsignedShort, "VEC4");
}

inline GltfFile make_two_bone_model(const ModelSpec& spec = {}) {
  GltfFile file;
  nlohmann::json attributes;
  std::vector<float> positions = kQuadPositions;
  std::vector<int> joints = kQuadJoints;
  std::vector<double> weights = kQuadWeights;
  if (!spec.indexed) {  // one vertex per triangle corner
    positions.clear(), joints.clear(), weights.clear();
    for (uint16_t i : kQuadIndices) {
      for (int c = 0; c < 3; ++c) positions.push_back(kQuadPositions[3 * i + c]);
      for (int k = 0; k < 4; ++k) {
        joints.push_back(kQuadJoints[4 * i + k]);
        weights.push_back(kQuadWeights[4 * i + k]);
      }
    }
  }
  attributes["POSITION"] = file.add_data(positions, kFloat, "VEC3");
  attributes["JOINTS_0"] = add_joints(file, joints, spec.joint_type);
  attributes["WEIGHTS_0"] = add_weights(file, weights, spec.weight_type);
  if (spec.second_influence_set) {
    // Move half of vertex 1's second influence into slot 4: same bone, same sum.
    std::vector<int> joints1(joints.size(), 0);
    std::vector<double> weights1(weights.size(), 0.0);
    weights[1 * 4 + 1] = 0.25;
    joints1[1 * 4 + 0] = 1;
    weights1[1 * 4 + 0] = 0.25;
    attributes["WEIGHTS_0"] = add_weights(file, weights, spec.weight_type);
    attributes["JOINTS_1"] = add_joints(file, joints1, spec.joint_type);
    attributes["WEIGHTS_1"] = add_weights(file, weights1, spec.weight_type);
  }
  nlohmann::json primitive = {{"attributes", attributes}};
  if (spec.indexed) primitive["indices"] = file.add_data(kQuadIndices, kUnsignedShort, "SCALAR");

  const int rigid_positions =
      file.add_data(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, kFloat, "VEC3");
  const int rigid_normals =
      file.add_data(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3");
  const int rigid_indices =
      file.add_data(std::vector<uint8_t>{0, 1, 2, 0}, kUnsignedByte, "SCALAR");
  file.accessor(rigid_indices)["count"] = 3;  // the 4th byte is padding

  const std::vector<float> inverse_bind = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0,  0, 1,
                                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, -1, 0, 1};
  const double s = std::sqrt(0.5);
  file.doc["meshes"] = {
      {{"name", "quad"}, {"primitives", {primitive}}},
      {{"name", "tri"},
       {"primitives",
        {{{"attributes", {{"POSITION", rigid_positions}, {"NORMAL", rigid_normals}}},
          {"indices", rigid_indices}}}}}};
  file.doc["nodes"] = {{{"name", "skinned"}, {"mesh", 0}, {"skin", 0}, {"translation", {5, 5, 5}}},
                       {{"name", "upper"},
                        {"translation", {1, 0, 0}},
                        {"rotation", {0, 0, s, s}},
                        {"children", {2, 3}}},
                       {{"name", "lower"}, {"translation", {0, 1, 0}}, {"scale", {2, 2, 2}}},
                       {{"name", "rigid"}, {"mesh", 1}, {"translation", {0, 0, 2}}}};
  file.doc["skins"] = {
      {{"joints", {1, 2}}, {"inverseBindMatrices", file.add_data(inverse_bind, kFloat, "MAT4")}}};
  file.doc["scenes"] = {{{"nodes", {0, 1}}}};
  file.doc["scene"] = 0;
  return file;
}

// Posed positions computed by hand (see the header comment): M0 = T(1,0,0) R T(-1,0,0),
// M1 = T(1,0,0) R T(0,1,0) S(2) T(-1,-1,0), R = 90 degrees about z.
inline const std::vector<float> kQuadPosedByHand = {1, 0, 0, -0.75f, 0, 0, 1, 1, 0, -2, 0, 0};
// The rigid triangle: T(1,0,0) R T(0,0,2).
inline const std::vector<float> kTrianglePosedByHand = {1, 0, 2, 1, 1, 2, 0, 0, 2};

}  // namespace skinray::test
