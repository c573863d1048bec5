// Small generated meshes and rigs for the skinning tests (no dependence on scenes/).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "skinning/character.h"
#include "skinning/posing.h"
#include "skinning/skinning_job.h"

namespace skinray::testing {

// A (segments+1) x (segments+1) grid over [x0,x1] x [y0,y1] in the plane through `origin`
// spanned by the orthonormal u, v (normal u x v), counter-clockwise seen from the normal.
// Weights from `weights(s, t)` (one value per bone, s/t the plane coordinates).
inline RestMesh grid_mesh(int segments, double x0, double x1, double y0, double y1,
                          glm::dvec3 origin, glm::dvec3 u, glm::dvec3 v, int bones,
                          const std::function<std::vector<double>(double, double)>& weights) {
  RestMesh mesh;
  mesh.influences_per_vertex = bones;
  for (int j = 0; j <= segments; ++j)
    for (int i = 0; i <= segments; ++i) {
      const double s = x0 + (x1 - x0) * i / segments, t = y0 + (y1 - y0) * j / segments;
      mesh.positions.push_back(glm::vec3(origin + s * u + t * v));
      const std::vector<double> w = weights(s, t);
      for (int b = 0; b < bones; ++b) {
        mesh.joints.push_back(static_cast<uint16_t>(b));
        mesh.weights.push_back(static_cast<float>(w[b]));
      }
    }
  const int row = segments + 1;
  for (int j = 0; j < segments; ++j)
    for (int i = 0; i < segments; ++i) {
      const unsigned a = j * row + i, b = a + 1, c = a + row, d = c + 1;
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
  return mesh;
}

// The quads between consecutive rings of a tube of `rings` rings of `around` vertices (ring j's
// vertex i at j * around + i), two triangles each, outward by the winding.
inline void add_tube_triangles(RestMesh& mesh, int around, int rings) {
  for (int j = 0; j + 1 < rings; ++j)
    for (int i = 0; i < around; ++i) {
      const unsigned a = j * around + i, b = j * around + (i + 1) % around;
      const unsigned c = a + around, d = b + around;
      mesh.triangles.push_back({a, b, d});
      mesh.triangles.push_back({a, d, c});
    }
}

// A closed-around cylinder along x from 0 to `length`, radius `radius`, `around` segments
// around and `along` rings, two bones with a smooth blend across x = length / 2 over
// `blend` (weights from a smoothstep). Outward normals by the winding.
inline RestMesh cylinder_mesh(int around, int along, double length, double radius, double blend) {
  RestMesh mesh;
  mesh.influences_per_vertex = 2;
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      const double x = length * j / along;
      const double phi = 2.0 * std::numbers::pi * i / around;
      mesh.positions.push_back(
          glm::vec3(glm::dvec3(x, radius * std::cos(phi), radius * std::sin(phi))));
      double s = std::clamp((x - 0.5 * length) / blend + 0.5, 0.0, 1.0);
      s = s * s * (3.0 - 2.0 * s);
      mesh.joints.push_back(0), mesh.joints.push_back(1);
      mesh.weights.push_back(static_cast<float>(1.0 - s));
      mesh.weights.push_back(static_cast<float>(s));
    }
  add_tube_triangles(mesh, around, along + 1);
  return mesh;
}

// A three-joint chain: a tube along x of `rings` rings (`around` vertices each) at
// x = spacing * (j + 1/2), so that no ring lies on a joint; bone 0 until x = first_joint,
// bone 1 until second_joint, bone 2 after, with a smoothstep blend of width `blend` across each
// joint (at most two bones per vertex). A ring is on bone 0 when x < first_joint, on bone 1 when
// first_joint < x < second_joint and on bone 2 after (its largest weight).
inline RestMesh chain_mesh(int around, int rings, double spacing, double radius, double first_joint,
                           double second_joint, double blend) {
  RestMesh mesh;
  mesh.influences_per_vertex = 3;
  auto smooth = [blend](double x, double joint) {
    const double s = std::clamp((x - joint) / blend + 0.5, 0.0, 1.0);
    return s * s * (3.0 - 2.0 * s);
  };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < around; ++i) {
      const double x = spacing * (j + 0.5);
      const double phi = 2.0 * std::numbers::pi * i / around;
      mesh.positions.push_back(
          glm::vec3(glm::dvec3(x, radius * std::cos(phi), radius * std::sin(phi))));
      const double s1 = smooth(x, first_joint), s2 = smooth(x, second_joint);
      const double w[3] = {1.0 - s1, s1 - s2, s2};  // second_joint - first_joint > blend
      for (int b = 0; b < 3; ++b) {
        mesh.joints.push_back(static_cast<uint16_t>(b));
        mesh.weights.push_back(static_cast<float>(w[b]));
      }
    }
  add_tube_triangles(mesh, around, rings);
  return mesh;
}

// A character whose bones are root nodes with the given matrices (inverse binds identity),
// so that bone i's matrix is exactly matrices[i]; one skinned part.
inline Character matrix_rig(const RestMesh& mesh, const std::vector<glm::dmat4>& matrices) {
  Character c;
  c.name = "test";
  c.source = "generated";
  Skin skin;
  skin.name = "skin";
  for (std::size_t i = 0; i < matrices.size(); ++i) {
    Node node;
    node.name = "bone" + std::to_string(i);
    node.rest.matrix = matrices[i];
    c.nodes.push_back(node);
    skin.joints.push_back(static_cast<int>(i));
    skin.inverse_bind.push_back(glm::dmat4(1.0));
  }
  Node mesh_node;
  mesh_node.name = "mesh";
  c.nodes.push_back(mesh_node);
  c.skins.push_back(skin);
  Part part;
  part.name = "body";
  part.node = static_cast<int>(c.nodes.size()) - 1;
  part.skin = 0;
  part.mesh = mesh;
  c.parts.push_back(part);
  return c;
}

inline glm::dmat4 rotation(double degrees, glm::dvec3 axis) {
  return glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::normalize(axis));
}

// Prepares, samples the rest pose and poses every method.
struct PosedRig {
  PreparedCharacter prepared;
  FramePose pose;
  PosedCharacter posed;
};

inline PosedRig pose_all(const Character& character, const PrepareOptions& options = {}) {
  PosedRig rig;
  rig.prepared = prepare_character(character, options);
  rig.pose = sample_frame_pose(character, -1, 0.0);
  rig.posed = pose_character(rig.prepared, rig.pose, kLinearBlendMethods);
  return rig;
}

inline glm::dvec3 normal_at(const PosedCharacter& posed, NormalMethod m, std::size_t v,
                            std::size_t part = 0) {
  return glm::dvec3(posed.parts[part].normals[method_index(m)][v]);
}

}  // namespace skinray::testing
