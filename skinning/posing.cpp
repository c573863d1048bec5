#include "skinning/posing.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "skinning/animation.h"
#include "skinning/kernel/tangent_projection.h"
#include "skinning/morph_targets.h"
#include "skinning/tangent_generation.h"

namespace skinray {

std::string part_label(const Character& character, std::size_t p) {
  const Part& part = character.parts[p];
  return character.source + ": part " + std::to_string(p) +
         (part.name.empty() ? std::string() : " '" + part.name + "'");
}

namespace {

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// Below this many vertices a part is skinned in one piece on the calling thread.
constexpr std::size_t kParallelVertices = 1 << 16;

// Runs `job` over its vertices: large parts in ranges through the caller's `parallel`.
void run_job(const SkinningJob& job, const ParallelRanges& parallel, SkinningCounters* counters) {
  const std::size_t n = job.vertex_count;
  if (n < kParallelVertices || !parallel) {
    job.Run(counters);
    return;
  }
  std::atomic<std::size_t> fallbacks{0}, tangent_fallbacks{0};
  parallel(n, [&](std::size_t begin, std::size_t end) {
    SkinningCounters range;
    job.Run(begin, end, &range);
    fallbacks += range.fallback_vertices;
    tangent_fallbacks += range.tangent_fallback_vertices;
  });
  counters->fallback_vertices += fallbacks;
  counters->tangent_fallback_vertices += tangent_fallbacks;
}

// The recomputed method's tangents: MikkTSpace on the posed mesh (positions relative to the
// frame origin), its recomputed normals and the rest mesh's normal-map UVs. Each vertex takes
// the frame of its first corner (tangents generated at load give every vertex one frame, and
// UVs do not move), projected on its normal and normalized. Returns how many vertices got
// tangent_frame(N)'s t1 instead: those in no triangle or whose frame lies along the normal, or
// all of them when the mesh has no UVs (its tangents came from the file).
std::size_t recomputed_tangents(const RestMesh& rest, const Vec3Soa& positions,
                                const Vec3Soa& normals, Vec3Soa& out) {
  const std::size_t n = positions.size();
  out.resize(n);
  std::vector<bool> set(n, false);
  const std::vector<glm::vec2>& uvs = rest.normal_map_texcoords();
  if (uvs.size() == n) {
    std::vector<glm::vec3> p(n), nn(n);
    for (std::size_t v = 0; v < n; ++v) p[v] = positions[v], nn[v] = normals[v];
    const CornerTangents corners = mikktspace_corner_tangents({p, nn, uvs, rest.triangles});
    for (std::size_t t = 0; t < rest.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = rest.triangles[t][k];
        if (set[v]) continue;
        set[v] = true;
        const glm::vec4 c = corners.corners[3 * t + k];
        out.x[v] = c.x, out.y[v] = c.y, out.z[v] = c.z;
      }
  }
  std::size_t fallbacks = 0;
  for (std::size_t v = 0; v < n; ++v) {
    glm::vec3 t;
    if (!project_tangent(out[v], normals[v], &t)) ++fallbacks;  // an unset vertex is (0, 0, 0)
    out.x[v] = t.x, out.y[v] = t.y, out.z[v] = t.z;
  }
  return fallbacks;
}

}  // namespace

Vec3Soa PosedCharacter::world_positions(std::size_t part) const {
  Vec3Soa world;
  world.resize(parts[part].positions.size());
  for (std::size_t v = 0; v < world.size(); ++v) {
    const glm::vec3 p(world_position(part, v));
    world.x[v] = p.x, world.y[v] = p.y, world.z[v] = p.z;
  }
  return world;
}

std::size_t PreparedCharacter::triangle_count() const {
  std::size_t triangles = 0;
  for (const PreparedMesh& mesh : parts) triangles += mesh.triangles.size();
  return triangles;
}

void PreparedCharacter::check_has_triangles() const {
  std::size_t degenerate = 0;
  for (const PreparedMesh& mesh : parts) degenerate += mesh.report.degenerate_triangles;
  if (triangle_count() == degenerate)
    throw InputError(character->source + ": no triangles" +
                     (degenerate
                          ? " of non-zero area (" + std::to_string(degenerate) + " degenerate)"
                          : std::string()) +
                     ": nothing to render or measure (points, lines and other primitive modes "
                     "are ignored; see the warnings)");
}

std::size_t PreparedCharacter::flat_shaded_parts() const {
  return std::count_if(parts.begin(), parts.end(),
                       [](const PreparedMesh& p) { return p.flat_shaded; });
}

std::size_t PreparedCharacter::flat_shaded_vertices() const {
  std::size_t count = 0;
  for (const PreparedMesh& p : parts) count += p.flat_shaded ? p.vertex_count : 0;
  return count;
}

bool flat_shaded(const Part& part, const PrepareOptions& options) {
  return part.source_mesh >= 0 && part.mesh.normals.empty() && !options.smooth_missing_normals;
}

void unweld_flat_shaded_parts(Character& character, const PrepareOptions& options) {
  for (std::size_t p = 0; p < character.parts.size(); ++p) {
    Part& part = character.parts[p];
    if (!flat_shaded(part, options)) continue;
    for (const glm::uvec3& t : part.mesh.triangles)
      for (int c = 0; c < 3; ++c)
        if (t[c] >= part.mesh.positions.size())
          throw InputError(part_label(character, p) + ": a triangle uses vertex " +
                           std::to_string(t[c]) + " of " +
                           std::to_string(part.mesh.positions.size()));
    part.mesh = split_shared_vertices(part.mesh, nullptr);
  }
}

PreparedCharacter prepare_character(const Character& character, const PrepareOptions& options) {
  PreparedCharacter out;
  out.character = &character;
  out.parts.reserve(character.parts.size());
  for (std::size_t p = 0; p < character.parts.size(); ++p) {
    const Part& part = character.parts[p];
    const std::string what = part_label(character, p);
    if (part.skin >= static_cast<int>(character.skins.size()))
      throw InputError(what + ": skin " + std::to_string(part.skin) + " does not exist");
    if (part.skin < 0) {
      if (part.node < 0 || part.node >= static_cast<int>(character.nodes.size()))
        throw InputError(what + ": node " + std::to_string(part.node) + " does not exist");
      // Not skinned: any joints in the file are ignored (glTF); one rigid slot.
      RestMesh rigid = part.mesh;
      rigid.influences_per_vertex = 0;
      rigid.joints.clear();
      rigid.weights.clear();
      out.parts.push_back(prepare_rest_mesh(rigid, options, what, flat_shaded(part, options)));
      continue;
    }
    const Skin& skin = character.skins[part.skin];
    if (skin.joints.empty()) throw InputError(what + ": skin '" + skin.name + "' has no joints");
    for (uint16_t j : part.mesh.joints)
      if (j >= skin.joints.size())
        throw InputError(what + ": joint index " + std::to_string(j) + " is outside skin '" +
                         skin.name + "' (" + std::to_string(skin.joints.size()) + " joints)");
    out.parts.push_back(prepare_rest_mesh(part.mesh, options, what, flat_shaded(part, options)));
  }
  return out;
}

FramePose sample_frame_pose(const Character& character, int animation, double time,
                            SkinningModel skinning, std::optional<glm::dvec3> origin) {
  FramePose pose;
  pose.skinning = skinning;
  pose.node_world = world_matrices(character, sample_local_transforms(character, animation, time));
  const std::size_t part_count = character.parts.size();

  // Bone matrices in double, in world space.
  std::vector<std::vector<glm::dmat4>> world_bones(part_count);
  glm::dvec3 translation_sum(0.0);
  std::size_t translation_count = 0;
  for (std::size_t p = 0; p < part_count; ++p) {
    const Part& part = character.parts[p];
    if (part.skin >= 0) {
      const Skin& skin = character.skins.at(part.skin);
      for (std::size_t i = 0; i < skin.joints.size(); ++i) {
        const glm::dmat4 inverse_bind =
            i < skin.inverse_bind.size() ? skin.inverse_bind[i] : glm::dmat4(1.0);
        world_bones[p].push_back(pose.node_world.at(skin.joints[i]) * inverse_bind);
      }
    } else {
      world_bones[p].push_back(pose.node_world.at(part.node));
    }
    for (const glm::dmat4& m : world_bones[p]) {
      if (!finite(m))
        throw InputError(part_label(character, p) + ": a bone matrix is not finite at time " +
                         std::to_string(time));
      translation_sum += glm::dvec3(m[3]);
      ++translation_count;
    }
  }
  // The mean bone translation: near the character, so float positions keep their precision.
  if (origin)
    pose.origin = *origin;
  else if (translation_count > 0)
    pose.origin = translation_sum / static_cast<double>(translation_count);

  pose.part_bones.resize(part_count);
  pose.part_bone_normals.resize(part_count);
  for (std::size_t p = 0; p < part_count; ++p) {
    for (glm::dmat4 m : world_bones[p]) {
      m[3] = glm::dvec4(glm::dvec3(m[3]) - pose.origin, 1.0);
      BoneMatrix bone;
      for (int r = 0; r < 3; ++r) {
        bone.row[r] = glm::vec4(static_cast<float>(m[0][r]), static_cast<float>(m[1][r]),
                                static_cast<float>(m[2][r]), static_cast<float>(m[3][r]));
        const glm::vec4& row = bone.row[r];
        if (!std::isfinite(row.x) || !std::isfinite(row.y) || !std::isfinite(row.z) ||
            !std::isfinite(row.w))
          throw InputError(part_label(character, p) + ": a bone matrix overflows float at time " +
                           std::to_string(time));
      }
      pose.part_bones[p].push_back(bone);
    }
    if (skinning == SkinningModel::kLinearBlend) {  // eq3's; no DQS method reads them
      pose.part_bone_normals[p].resize(pose.part_bones[p].size());
      compute_bone_normals(pose.part_bones[p], pose.part_bone_normals[p]);
    }
  }
  const std::vector<std::vector<float>> node_weights =
      sample_morph_weights(character, animation, time);
  pose.part_morph_weights.resize(part_count);
  for (std::size_t p = 0; p < part_count; ++p) {
    const int node = character.parts[p].node;
    if (node >= 0 && node < int(node_weights.size()) &&
        !character.parts[p].mesh.morph_targets.empty())
      pose.part_morph_weights[p] = node_weights[node];
  }
  if (skinning == SkinningModel::kDualQuaternion) {
    pose.part_bone_dqs.resize(part_count);
    for (std::size_t p = 0; p < part_count; ++p) {
      pose.part_bone_dqs[p].resize(pose.part_bones[p].size());
      compute_bone_dual_quaternions(pose.part_bones[p], pose.part_bone_dqs[p]);
    }
  }
  return pose;
}

PosedCharacter pose_character(const PreparedCharacter& prepared, const FramePose& pose,
                              std::span<const NormalMethod> methods, const ParallelRanges& parallel,
                              bool tangents) {
  PosedCharacter out;
  out.parts.resize(prepared.parts.size());
  out.origin = pose.origin;
  out.part_morph_weights = pose.part_morph_weights;
  bool want[kMethodCount] = {};
  for (NormalMethod m : methods) {
    if (m == NormalMethod::kLimit && !prepared.has_limit())
      throw std::invalid_argument("limit normals asked for without a limit surface");
    if (m != NormalMethod::kLimit && !skinning_has_method(pose.skinning, m))
      throw std::invalid_argument(std::string(method_name(m)) + " is not a method of " +
                                  std::string(skinning_description(pose.skinning)));
    want[method_index(m)] = true;
  }
  const bool dual_quaternion = pose.skinning == SkinningModel::kDualQuaternion;

  for (std::size_t p = 0; p < prepared.parts.size(); ++p) {
    const PreparedMesh& mesh = prepared.parts[p];
    PosedPart& posed = out.parts[p];
    const std::size_t n = mesh.vertex_count;
    Vec3Soa& relative = posed.positions;  // relative to pose.origin
    relative.resize(n);

    // A morphing part reads its morphed rest data: every method the positions, the
    // approximations the morphed rest normal and tangent, exact the morph's frame change.
    std::optional<MorphedRest> morphed;
    if (p < pose.part_morph_weights.size() &&
        morph_active(mesh.morph_targets, pose.part_morph_weights[p]))
      morphed = morph_rest(mesh, pose.part_morph_weights[p]);
    SkinningJob job;
    job.SetRest(mesh);
    if (morphed) job.rest_x = morphed->x, job.rest_y = morphed->y, job.rest_z = morphed->z;
    job.bones = pose.part_bones.at(p);
    job.bone_normals = pose.part_bone_normals.at(p);
    job.skinning = pose.skinning;
    if (dual_quaternion) job.bone_dqs = pose.part_bone_dqs.at(p);
    // The positions are skinned once, by the frame's first job: with exact's normals when it is
    // asked for (exact writes the positions it skins), else with the first method's; each later
    // job writes its method's normals only.
    job.out_x = relative.x, job.out_y = relative.y, job.out_z = relative.z;
    std::string why;
    if (!job.Validate(&why))
      throw InputError(part_label(*prepared.character, p) + ": cannot be posed: " + why);
    const bool part_tangents = tangents && !mesh.tangent_c.empty() && !mesh.flat_shaded;
    bool positions_done = false;
    for (NormalMethod m : kAllMethods) {
      if (!want[method_index(m)] || method_facts(m).source != NormalSource::kSkinningLoop ||
          mesh.flat_shaded)
        continue;
      Vec3Soa& normals = posed.normals[method_index(m)];
      normals.resize(n);
      job.method = m;
      if (morphed && m == NormalMethod::kExact) {
        job.rest_nx = mesh.nx, job.rest_ny = mesh.ny, job.rest_nz = mesh.nz;
        job.rest_tc = mesh.tangent_c, job.rest_td = mesh.tangent_s;
        job.morph_vertices = morphed->region;
        job.morph_dt1 = morphed->dt1, job.morph_dt2 = morphed->dt2;
      } else if (morphed) {
        job.rest_nx = morphed->nx, job.rest_ny = morphed->ny, job.rest_nz = morphed->nz;
        job.rest_tc = morphed->tangent_c, job.rest_td = morphed->tangent_s;
        job.morph_vertices = {}, job.morph_dt1 = job.morph_dt2 = {};
      }
      if (positions_done) job.out_x = job.out_y = job.out_z = {};
      job.out_nx = normals.x, job.out_ny = normals.y, job.out_nz = normals.z;
      if (part_tangents) {
        Vec3Soa& t = posed.tangents[method_index(m)];
        t.resize(n);
        job.out_tx = t.x, job.out_ty = t.y, job.out_tz = t.z;
      }
      const bool cofactor = part_tangents && m == NormalMethod::kExact;
      if (cofactor) {
        auto& [ct, cs, cn] = posed.exact_cofactor;
        ct.resize(n), cs.resize(n), cn.resize(n);
        job.out_cof_tx = ct.x, job.out_cof_ty = ct.y, job.out_cof_tz = ct.z;
        job.out_cof_sx = cs.x, job.out_cof_sy = cs.y, job.out_cof_sz = cs.z;
        job.out_cof_nx = cn.x, job.out_cof_ny = cn.y, job.out_cof_nz = cn.z;
      }
      SkinningCounters counters;
      run_job(job, parallel, &counters);
      out.fallback_vertices[method_index(m)] += counters.fallback_vertices;
      out.tangent_fallback_vertices[method_index(m)] += counters.tangent_fallback_vertices;
      positions_done = true;
      if (cofactor) {
        job.out_cof_tx = job.out_cof_ty = job.out_cof_tz = {};
        job.out_cof_sx = job.out_cof_sy = job.out_cof_sz = {};
        job.out_cof_nx = job.out_cof_ny = job.out_cof_nz = {};
      }
    }
    job.out_tx = job.out_ty = job.out_tz = {};
    job.out_nx = job.out_ny = job.out_nz = {};
    if (!positions_done) {  // no per-vertex method: positions only
      SkinningCounters counters;
      run_job(job, parallel, &counters);
    }
    const int limit = method_index(NormalMethod::kLimit);
    if (want[limit] && !mesh.flat_shaded && morphed)
      throw InputError(part_label(*prepared.character, p) +
                       ": the limit-surface reference does not follow morph targets, and this "
                       "part's are active (set their weights to 0 with --morph, or use another "
                       "reference)");
    if (want[limit] && !mesh.flat_shaded) {
      // The same bones and model on the limit rest data; its positions (on the limit surface)
      // are not the mesh's and are dropped.
      Vec3Soa limit_positions;
      limit_positions.resize(n);
      Vec3Soa& normals = posed.normals[limit];
      normals.resize(n);
      job.SetRest(prepared.limit_parts.at(p));
      job.method = NormalMethod::kExact;  // writes the positions it skins
      job.out_x = limit_positions.x, job.out_y = limit_positions.y, job.out_z = limit_positions.z;
      job.out_nx = normals.x, job.out_ny = normals.y, job.out_nz = normals.z;
      if (!job.Validate(&why))
        throw InputError(part_label(*prepared.character, p) +
                         ": its limit surface cannot be posed: " + why);
      SkinningCounters counters;
      run_job(job, parallel, &counters);
      out.fallback_vertices[limit] += counters.fallback_vertices;
    }
    const int recomputed = method_index(NormalMethod::kRecomputed);
    const bool any_normals =
        std::any_of(std::begin(want), std::end(want), [](bool w) { return w; });
    if (want[recomputed] || (mesh.flat_shaded && any_normals)) {
      // The posed mesh's own face-averaged normals over the rest weld groups; a point with no
      // valid posed face keeps its rest normal (counted as a fallback). Flat: no vertex is
      // shared, so this is each face's normal, and it serves every method.
      Vec3Soa faces;
      Vec3Soa& normals = want[recomputed] ? posed.normals[recomputed] : faces;
      normals.resize(n);
      const std::size_t fallbacks = area_weighted_normals(
          relative.x.data(), relative.y.data(), relative.z.data(), n, mesh.triangles,
          mesh.weld_group, mesh.weld_group_count, mesh.nx.data(), mesh.ny.data(), mesh.nz.data(),
          normals.x.data(), normals.y.data(), normals.z.data());
      for (NormalMethod m : kAllMethods) {
        const int i = method_index(m);
        if (!want[i] || (!mesh.flat_shaded && i != recomputed)) continue;
        if (i != recomputed) posed.normals[i] = normals;
        out.fallback_vertices[i] += fallbacks;
      }
      if (part_tangents && want[recomputed])
        out.tangent_fallback_vertices[recomputed] += recomputed_tangents(
            prepared.character->parts[p].mesh, relative, normals, posed.tangents[recomputed]);
    }
  }
  Bounds bounds;
  for (std::size_t p = 0; p < out.parts.size(); ++p) {
    const Vec3Soa& positions = out.parts[p].positions;
    for (std::size_t v = 0; v < positions.size(); ++v) {
      const glm::vec3 q = positions[v];
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        throw InputError(part_label(*prepared.character, p) + ": vertex " + std::to_string(v) +
                         " posed is not finite (the pose's coordinates overflow float)");
      bounds.extend(q);
    }
  }
  if (!bounds.empty()) out.bounds = bounds;
  return out;
}

PosedCharacter pose_at(const PreparedCharacter& prepared, int animation, double time,
                       std::span<const NormalMethod> methods, const ParallelRanges& parallel,
                       SkinningModel skinning, bool tangents, std::optional<glm::dvec3> origin) {
  return pose_character(prepared,
                        sample_frame_pose(*prepared.character, animation, time, skinning, origin),
                        methods, parallel, tangents);
}

}  // namespace skinray
