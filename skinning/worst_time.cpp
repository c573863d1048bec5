#include "skinning/worst_time.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "skinning/angle_error.h"
#include "skinning/animation.h"
#include "skinning/base/input_error.h"
#include "skinning/error_over_time.h"

namespace skinray {

namespace {

// A method's normals of part p, checked against the prepared vertex count the areas were made
// for, as grouped_angles checks them.
const Vec3Soa& normals_of(const PosedCharacter& posed, std::size_t p, NormalMethod m,
                          std::size_t vertex_count) {
  const Vec3Soa& normals = posed.parts.at(p).normals[method_index(m)];
  if (normals.size() != vertex_count)
    throw std::invalid_argument("area_weighted_error_deg: the posed character has no '" +
                                std::string(method_name(m)) + "' normals");
  return normals;
}

}  // namespace

RestVertexAreas rest_vertex_areas(const PreparedCharacter& prepared) {
  RestVertexAreas areas;
  areas.per_part.resize(prepared.parts.size());
  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    const PreparedMesh& mesh = prepared.parts[p];
    if (mesh.flat_shaded) continue;
    std::vector<double>& a = areas.per_part[p];
    a.assign(mesh.vertex_count, 0.0);
    auto position = [&](uint32_t v) { return glm::dvec3(mesh.x[v], mesh.y[v], mesh.z[v]); };
    for (const glm::uvec3& t : mesh.triangles) {
      const glm::dvec3 x0 = position(t[0]);
      const double third =
          glm::length(glm::cross(position(t[1]) - x0, position(t[2]) - x0)) / 6.0;  // A / 3
      for (int c = 0; c < 3; ++c) a[t[c]] += third;
      areas.total += 3.0 * third;
    }
  }
  return areas;
}

double area_weighted_error_deg(const RestVertexAreas& areas, const PosedCharacter& posed,
                               NormalMethod method) {
  if (areas.per_part.size() != posed.parts.size())
    throw std::invalid_argument("area_weighted_error_deg: the areas are not of this character");
  if (!(areas.total > 0.0)) return 0.0;
  double sum = 0.0;
  for (std::size_t p = 0; p < areas.per_part.size(); ++p) {
    const std::vector<double>& a = areas.per_part[p];
    if (a.empty()) continue;
    const Vec3Soa& normals = normals_of(posed, p, method, a.size());
    const Vec3Soa& exact = normals_of(posed, p, NormalMethod::kExact, a.size());
    for (std::size_t v = 0; v < a.size(); ++v)
      if (a[v] > 0.0) sum += a[v] * angle_degrees(glm::dvec3(normals[v]), glm::dvec3(exact[v]));
  }
  return sum / areas.total;
}

double area_weighted_error_deg(const PreparedCharacter& prepared, const PosedCharacter& posed,
                               NormalMethod method) {
  return area_weighted_error_deg(rest_vertex_areas(prepared), posed, method);
}

WorstTime worst_error_time(const PreparedCharacter& prepared, int animation, NormalMethod method,
                           SkinningModel skinning, const ParallelRanges& parallel,
                           const WorstTimeSearch& search) {
  const Character& character = *prepared.character;
  if (animation < -1 || animation >= static_cast<int>(character.animations.size()))
    throw InputError("the worst time needs an animation; '" + character.source + "' has " +
                     (character.animations.empty() ? std::string("none")
                                                   : "no animation #" + std::to_string(animation)));
  if (search.samples < 2 || search.refine_rounds < 0 ||
      (search.refine_rounds > 0 && search.refine_samples < 2))
    throw InputError("the worst time search needs at least 2 samples and 2 per refinement round (" +
                     std::to_string(search.samples) + " samples, " +
                     std::to_string(search.refine_rounds) + " rounds of " +
                     std::to_string(search.refine_samples) + ")");
  std::vector<NormalMethod> methods = {NormalMethod::kExact};
  if (method != NormalMethod::kExact) methods.push_back(method);
  const RestVertexAreas areas = rest_vertex_areas(prepared);

  WorstTime best;
  bool found = false;
  // Poses one time and keeps it when it is worse by more than float noise (a millionth): the
  // first evaluated wins a tie, so the coarse grid's times (the clip's ends among them, where a
  // growing bend peaks) win over refined ones that differ only in the last digits, and within
  // the grid the earliest wins.
  auto evaluate = [&](double time) {
    const PosedCharacter posed = pose_at(prepared, animation, time, methods, parallel, skinning);
    const double error = area_weighted_error_deg(areas, posed, method);
    ++best.poses;
    if (!found || error > best.error_deg * (1.0 + kWorstTimeTieTolerance)) {
      best.time = time;
      best.error_deg = error;
      found = true;
    }
  };
  if (animation < 0) {
    evaluate(0.0);
    return best;
  }
  const Animation& anim = character.animations[animation];
  const double end = anim.end_time();  // the clip is [0, end]
  if (!(end > 0.0)) {                  // a pose: one time only, nothing to search
    evaluate(0.0);
    return best;
  }
  for (double time : evenly_spaced_times(anim, search.samples)) evaluate(time);
  double spacing = end / (search.samples - 1);
  for (int round = 0; round < search.refine_rounds; ++round) {
    const double lo = std::max(0.0, best.time - spacing);
    const double hi = std::min(end, best.time + spacing);
    const int n = search.refine_samples;
    for (int i = 0; i < n; ++i) evaluate(i + 1 == n ? hi : lo + (hi - lo) * i / (n - 1));
    spacing = (hi - lo) / (n - 1);
  }
  return best;
}

glm::dvec3 front_direction(const Character& character, int animation, double time) {
  const glm::dvec3 rest_front(0.0, 0.0, character.front_faces_minus_z ? -1.0 : 1.0);
  // The root of the first skin with joints: its first joint whose parent is outside the skin.
  int root = -1;
  for (const Skin& skin : character.skins) {
    for (std::size_t i = 0; i < skin.joints.size() && root < 0; ++i) {
      const int joint = skin.joints[i];
      if (joint < 0 || joint >= static_cast<int>(character.nodes.size())) continue;
      const int parent = character.nodes[joint].parent;
      if (std::find(skin.joints.begin(), skin.joints.end(), parent) != skin.joints.end()) continue;
      root = joint;
    }
    if (!skin.joints.empty()) break;
  }
  if (root < 0) {
    // A bad animation index is an error whether or not there is a skin to turn.
    if (animation >= static_cast<int>(character.animations.size()))
      sample_local_transforms(character, animation, time);
    return rest_front;
  }
  // The root's motion from the rest pose, where the asset faces rest_front as drawn: its world
  // matrix at `time` after the inverse of its rest one (the inverse bind matrix would measure
  // from the bind pose instead, which a Z-up export or a bind pose other than the rest turns).
  const glm::dmat3 at_time(
      world_matrices(character, sample_local_transforms(character, animation, time))[root]);
  const glm::dmat3 at_rest(
      world_matrices(character, sample_local_transforms(character, -1, 0.0))[root]);
  const double det = glm::determinant(at_rest);
  if (!std::isfinite(det) || std::abs(det) < 1e-12) return rest_front;
  const glm::dvec3 turned = at_time * glm::inverse(at_rest) * rest_front;
  const double length = glm::length(turned);
  if (!(length > 0.0)) return rest_front;  // a bone scaled to nothing (or not finite)
  const glm::dvec3 horizontal(turned.x / length, 0.0, turned.z / length);
  const double horizontal_length = glm::length(horizontal);
  if (!(horizontal_length >= 1e-3)) return rest_front;
  return horizontal / horizontal_length;
}

}  // namespace skinray
