// Small hand-built characters for renderer tests: a UV sphere and quads, posed directly
// (rest = posed), so the tests need nothing from skinning/ beyond its plain data types.
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>

#include <glm/glm.hpp>

#include "skinning/posing.h"

namespace skinray::test {

// One character whose parts are given as posed geometry; every method's normals start equal
// to `normals` (tests overwrite some of them).
struct TestScene {
  std::unique_ptr<Character> character = std::make_unique<Character>();
  PreparedCharacter prepared;
  PosedCharacter posed;

  // Adds a part; returns its index.
  int add_part(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
               const std::vector<glm::uvec3>& triangles, glm::vec4 color,
               const std::vector<glm::vec2>& uvs = {}) {
    Part part;
    part.name = "part" + std::to_string(character->parts.size());
    part.material = int(character->materials.size());
    Material material;
    material.base_color_factor = color;
    character->materials.push_back(material);
    part.mesh.positions = positions;
    part.mesh.normals = normals;
    part.mesh.uvs = uvs;
    part.mesh.triangles = triangles;
    character->parts.push_back(part);

    PreparedMesh mesh;
    mesh.vertex_count = positions.size();
    mesh.triangles = triangles;
    prepared.parts.push_back(mesh);
    prepared.character = character.get();

    PosedPart posed_part;
    posed_part.positions.resize(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
      posed_part.positions.x[i] = positions[i].x;
      posed_part.positions.y[i] = positions[i].y;
      posed_part.positions.z[i] = positions[i].z;
    }
    for (Vec3Soa& n : posed_part.normals) {
      n.resize(normals.size());
      for (std::size_t i = 0; i < normals.size(); ++i)
        n.x[i] = normals[i].x, n.y[i] = normals[i].y, n.z[i] = normals[i].z;
    }
    posed.parts.push_back(posed_part);
    update_bounds();
    return int(character->parts.size()) - 1;
  }

  void set_normals(int part, NormalMethod method, const std::vector<glm::vec3>& normals) {
    Vec3Soa& n = posed.parts[part].normals[method_index(method)];
    for (std::size_t i = 0; i < normals.size(); ++i)
      n.x[i] = normals[i].x, n.y[i] = normals[i].y, n.z[i] = normals[i].z;
  }

  void update_bounds() {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const PosedPart& p : posed.parts)
      for (std::size_t i = 0; i < p.positions.size(); ++i) {
        lo = glm::min(lo, p.positions[i]);
        hi = glm::max(hi, p.positions[i]);
      }
    posed.bounds = Bounds{lo, hi};
  }
};

struct MeshData {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::uvec3> triangles;
  std::vector<glm::vec2> uvs;
};

// UV sphere, counter-clockwise seen from outside, radial normals.
inline MeshData make_sphere(glm::vec3 center, float radius, int segments, int rings) {
  MeshData m;
  for (int r = 0; r <= rings; ++r) {
    const double theta = std::numbers::pi * r / rings;  // from +Y down
    for (int s = 0; s <= segments; ++s) {
      const double phi = 2.0 * std::numbers::pi * s / segments;
      const glm::vec3 n(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                        float(-std::sin(theta) * std::sin(phi)));
      m.normals.push_back(n);
      m.positions.push_back(center + radius * n);
      m.uvs.push_back({float(s) / segments, float(r) / rings});
    }
  }
  const unsigned row = unsigned(segments + 1);
  for (unsigned r = 0; r < unsigned(rings); ++r)
    for (unsigned s = 0; s < unsigned(segments); ++s) {
      const unsigned a = r * row + s, b = a + row;
      m.triangles.push_back({a, b, a + 1});
      m.triangles.push_back({a + 1, b, b + 1});
    }
  return m;
}

// Axis-aligned quad in the plane y = height, [x0, x1] x [z0, z1], normal +Y.
inline MeshData make_quad_y(float height, float x0, float x1, float z0, float z1) {
  MeshData m;
  m.positions = {{x0, height, z0}, {x1, height, z0}, {x1, height, z1}, {x0, height, z1}};
  m.normals.assign(4, glm::vec3(0.0f, 1.0f, 0.0f));
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};  // counter-clockwise seen from +Y
  return m;
}

inline int add_mesh(TestScene& scene, const MeshData& m, glm::vec4 color) {
  return scene.add_part(m.positions, m.normals, m.triangles, color, m.uvs);
}

// Image coordinates (pixels, continuous) of a world point.
inline glm::vec2 project(const Camera& camera, glm::vec3 p, int width, int height) {
  const glm::vec3 d = p - camera.position;
  const float z = glm::dot(d, camera.forward);
  const float t = std::tan(glm::radians(camera.vertical_fov_deg) * 0.5f);
  const float sx = glm::dot(d, camera.right) / (z * t * camera.aspect);
  const float sy = glm::dot(d, camera.up) / (z * t);
  return {(sx + 1.0f) * 0.5f * float(width), (1.0f - sy) * 0.5f * float(height)};
}

}  // namespace skinray::test
