// Compares a meshopt-compressed (and quantized) variant of a character with its original:
// vertices matched by nearest rest position (compression may reorder and deduplicate them),
// then rest positions, weights by joint name, posed positions and normals, each against a
// tolerance derived from the bit depths the compressor used. Shared by the built-in and the
// shared-character tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/angle_error.h"
#include "skinning/posing.h"

namespace skinray::test {

// The bit depths of the compressor's quantization (gltfpack's defaults; gltf-transform's
// quantize defaults are finer for normals, so these bound both).
struct QuantizationBits {
  int position = 14;  // of the mesh's largest extent
  int normal = 8;     // signed normalized (octahedral in -cc)
  int weight = 8;     // unsigned normalized
  int rotation = 12;  // animation quaternions
};

// One vertex of a posed character, in world space, with its influences by joint node name.
struct WorldVertex {
  glm::dvec3 rest, posed;
  glm::dvec3 rest_normal, posed_normal;   // the blended method's (A n')
  std::map<std::string, double> weights;  // normalized, by joint node name
  // Sum over its influences of |M_i v - posed|: how far a weight's error can move it, per unit.
  double bone_spread = 0;
};

inline std::vector<WorldVertex> world_vertices(const Character& c, int animation, double time) {
  const PreparedCharacter prepared = prepare_character(c);
  const std::array<NormalMethod, 1> methods = {NormalMethod::kBlended};
  const int blended = method_index(NormalMethod::kBlended);
  const glm::dvec3 origin(0.0);
  const PosedCharacter rest = pose_character(
      prepared, sample_frame_pose(c, -1, 0.0, SkinningModel::kLinearBlend, origin), methods);
  const FramePose frame =
      sample_frame_pose(c, animation, time, SkinningModel::kLinearBlend, origin);
  const PosedCharacter posed = pose_character(prepared, frame, methods);
  std::vector<WorldVertex> out;
  for (std::size_t p = 0; p < c.parts.size(); ++p) {
    const Part& part = c.parts[p];
    const RestMesh& mesh = part.mesh;
    const PreparedMesh& prepared_mesh = prepared.parts[p];
    for (std::size_t v = 0; v < rest.parts[p].positions.size(); ++v) {
      const std::size_t source =
          prepared_mesh.source_vertex.empty() ? v : prepared_mesh.source_vertex[v];
      WorldVertex w;
      w.rest = rest.world_position(p, v);
      w.posed = posed.world_position(p, v);
      w.rest_normal = rest.parts[p].normals[blended][v];
      w.posed_normal = posed.parts[p].normals[blended][v];
      const int k = mesh.influences_per_vertex;
      double sum = 0.0;
      for (int i = 0; i < k; ++i) sum += mesh.weights[source * k + i];
      for (int i = 0; i < k; ++i) {
        const double weight = mesh.weights[source * k + i];
        if (weight == 0.0) continue;
        const int node = c.skins[part.skin].joints[mesh.joints[source * k + i]];
        w.weights[c.nodes[node].name] += weight / sum;
        const BoneMatrix& bone = frame.part_bones[p][mesh.joints[source * k + i]];
        const glm::vec4 rest_position(mesh.positions[source], 1.0f);
        const glm::dvec3 copy(glm::dot(bone.row[0], rest_position),
                              glm::dot(bone.row[1], rest_position),
                              glm::dot(bone.row[2], rest_position));
        w.bone_spread += glm::length(copy - w.posed);
      }
      if (k == 0) w.weights[c.nodes[part.node].name] = 1.0;
      out.push_back(w);
    }
  }
  return out;
}

inline std::size_t triangle_count(const Character& c) {
  std::size_t n = 0;
  for (const Part& part : c.parts) n += part.mesh.triangles.size();
  return n;
}

struct VariantFigures {
  double position_step = 0, position_error = 0;  // rest, world units
  double weight_step = 0, weight_error = 0;
  double posed_tolerance = 0, posed_error = 0;    // the largest per-vertex tolerance and error
  double posed_ratio = 0;                         // the largest error / its vertex's tolerance
  double normal_tolerance = 0, normal_error = 0;  // radians, posed blended normals
};

// Checks `variant` against `original` posed at `time` of animation `animation` (both).
inline VariantFigures expect_variant_poses_as_original(const Character& original,
                                                       const Character& variant, int animation,
                                                       double time,
                                                       const QuantizationBits& bits = {}) {
  VariantFigures f;
  EXPECT_EQ(triangle_count(variant), triangle_count(original));
  const std::vector<WorldVertex> a = world_vertices(original, animation, time);
  const std::vector<WorldVertex> b = world_vertices(variant, animation, time);
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  glm::dvec3 posed_lo = lo, posed_hi = hi;
  for (const WorldVertex& v : a) {
    lo = glm::min(lo, v.rest), hi = glm::max(hi, v.rest);
    posed_lo = glm::min(posed_lo, v.posed), posed_hi = glm::max(posed_hi, v.posed);
  }
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const double posed_diagonal = glm::length(posed_hi - posed_lo);
  // Half a step rounds; a whole one also covers the tool's bounds rounding.
  f.position_step = extent / ((1 << bits.position) - 1);
  f.weight_step = 1.0 / ((1 << bits.weight) - 1);
  const double normal_step = 1.0 / ((1 << (bits.normal - 1)) - 1);
  const double rotation_step = 1.0 / ((1 << (bits.rotation - 1)) - 1);
  // Per vertex: its rest position's step (bones do not scale here); each weight off by (twice) its
  // step moves it by that times the distance of that bone's copy M_i v from it; a quaternion
  // component's step turns a bone by about twice as much, times its lever (< the diagonal).
  auto posed_tolerance = [&](const WorldVertex& original) {
    return 2 * f.position_step + 2 * f.weight_step * original.bone_spread +
           2 * rotation_step * posed_diagonal;
  };
  f.normal_tolerance = 2 * normal_step + 4 * f.weight_step + 2 * rotation_step;
  EXPECT_FALSE(b.empty());
  for (const WorldVertex& v : b) {
    // The nearest original in rest position (ties at seams: the nearest normal among them).
    double best = std::numeric_limits<double>::max();
    const WorldVertex* match = nullptr;
    for (const WorldVertex& u : a) {
      const double d = glm::length(u.rest - v.rest) +
                       1e-3 * f.position_step * glm::length(u.rest_normal - v.rest_normal);
      if (d < best) best = d, match = &u;
    }
    f.position_error = std::max(f.position_error, glm::length(match->rest - v.rest));
    for (const auto& [joint, weight] : match->weights) {
      const auto it = v.weights.find(joint);
      f.weight_error =
          std::max(f.weight_error, std::abs(weight - (it == v.weights.end() ? 0.0 : it->second)));
    }
    for (const auto& [joint, weight] : v.weights)
      if (!match->weights.count(joint)) f.weight_error = std::max(f.weight_error, weight);
    const double posed_error = glm::length(match->posed - v.posed);
    f.posed_error = std::max(f.posed_error, posed_error);
    f.posed_tolerance = std::max(f.posed_tolerance, posed_tolerance(*match));
    f.posed_ratio = std::max(f.posed_ratio, posed_error / posed_tolerance(*match));
    const double cosine =
        glm::dot(glm::normalize(match->posed_normal), glm::normalize(v.posed_normal));
    f.normal_error = std::max(f.normal_error, std::acos(std::clamp(cosine, -1.0, 1.0)));
  }
  EXPECT_LE(f.position_error, f.position_step) << "rest positions";
  EXPECT_LE(f.weight_error, 2 * f.weight_step) << "weights (normalized, by joint name)";
  EXPECT_LE(f.posed_ratio, 1.0) << "posed positions: the worst error over its vertex's tolerance";
  EXPECT_LE(f.normal_error, f.normal_tolerance) << "posed normals (radians)";
  return f;
}

// The statistics `skinray stats --json` prints (tests/cli/stats_cli_test.cpp checks that it
// prints these): each method's angle error to the exact normal and to the recomputed one, at
// the same pose. Quantized normals (8 bits: 1/127 rad) move each of the two normals an error
// compares; 8-bit weights move the exact method's weight gradients too, most at the joint.
// Returns the largest change of a mean, in degrees.
inline double expect_stats_agree(const Character& original, const Character& variant, int animation,
                                 double time, const QuantizationBits& bits = {}) {
  auto stats = [&](const Character& c) {
    const PreparedCharacter prepared = prepare_character(c);
    return character_error_stats(
        prepared,
        pose_character(prepared, sample_frame_pose(c, animation, time), kLinearBlendMethods),
        kLinearBlendMethods);
  };
  const CharacterErrorStats a = stats(original), b = stats(variant);
  const double normal_deg = 180.0 / M_PI / ((1 << (bits.normal - 1)) - 1);
  double worst_mean = 0;
  for (NormalMethod method : kLinearBlendMethods) {
    if (method == NormalMethod::kExact) continue;
    const int i = method_index(method);
    for (const auto& [name, x, y] :
         {std::tuple{"vs_exact", a.vs_exact[i], b.vs_exact[i]},
          std::tuple{"vs_recomputed", a.vs_recomputed[i], b.vs_recomputed[i]}}) {
      SCOPED_TRACE(std::string(method_name(method)) + " " + name);
      worst_mean = std::max(worst_mean, std::abs(x.mean_deg - y.mean_deg));
      EXPECT_LE(std::abs(x.mean_deg - y.mean_deg), 2 * normal_deg);
      EXPECT_LE(std::abs(x.rms_deg - y.rms_deg), 2 * normal_deg);
      EXPECT_LE(std::abs(x.p95_deg - y.p95_deg), 4 * normal_deg);
      EXPECT_LE(std::abs(x.max_deg - y.max_deg), 8 * normal_deg);
    }
  }
  return worst_mean;
}

}  // namespace skinray::test
