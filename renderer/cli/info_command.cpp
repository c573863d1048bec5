// skinray info: what a character file holds and what loading and preparation did to it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "scenes/builtin_characters.h"
#include "scenes/gltf_loader.h"
#include "skinning/base/printable.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

struct InfoOptions {
  std::string model;
  std::string scene;
  int resolution = 0;
  bool smooth_missing_normals = false;
  bool allow_outside_uris = false;
  std::size_t max_input_bytes = std::size_t{1024} << 20;
};

std::string part_source(const Part& part, std::size_t index) {
  if (part.source_mesh < 0) return "part " + std::to_string(index);
  return "mesh " + std::to_string(part.source_mesh) + "." + std::to_string(part.source_primitive);
}

// Where a primitive's rest normals come from.
const char* normals_source(const Part& part, const PrepareReport& report) {
  if (report.flat_shaded) return "no NORMAL: flat shaded (glTF 2.0)";
  if (!report.normals_computed) return "from file";
  if (part.source_mesh < 0) return "computed";  // procedural: smooth by design
  return "no NORMAL: smoothed (--smooth-missing-normals)";
}

// Where a primitive's tangents come from (glTF TANGENT, or MikkTSpace for normal maps).
const char* tangents_source(const Part& part) {
  switch (part.mesh.tangent_source) {
    case RestMesh::TangentSource::kFile:
      return part.source_mesh < 0 ? "built-in" : "file";
    case RestMesh::TangentSource::kGenerated:
      return "generated";
    case RestMesh::TangentSource::kNone:
      break;
  }
  return "none";
}

// "  2.000 s  (3 channels)": the clip's length, which runs from 0 (glTF); when its keys start
// later, where (the first pose holds until then): "(3 channels, first key at 0.042 s)".
std::string clip_summary(const Animation& animation) {
  char text[64];
  std::snprintf(text, sizeof text, "%7.3f s  (%zu channels", animation.end_time(),
                animation.channels.size());
  std::string summary = text;
  if (animation.first_key_time() > 0.0) {
    std::snprintf(text, sizeof text, ", first key at %.3f s", animation.first_key_time());
    summary += text;
  }
  return summary + ")";
}

// Each node's morph targets: names, which deltas they carry (P position, N normal, T tangent),
// the default weights, and the animations whose weights channels drive them.
void print_morph_targets(const Character& character) {
  std::size_t nodes = 0;
  for (const Node& node : character.nodes) nodes += !node.morph_weights.empty();
  if (nodes == 0) return;
  std::printf("%-12s %zu node(s) with morph targets (--morph NAME=W sets a weight)\n", "morphs",
              nodes);
  for (std::size_t n = 0; n < character.nodes.size(); ++n) {
    const Node& node = character.nodes[n];
    if (node.morph_weights.empty()) continue;
    // The deltas of the node's first part (every primitive of a mesh has as many targets).
    const Part* part = nullptr;
    for (const Part& p : character.parts)
      if (p.node == static_cast<int>(n) && !p.mesh.morph_targets.empty()) part = &p;
    std::string animations;
    for (std::size_t a = 0; a < character.animations.size(); ++a)
      for (const AnimationChannel& channel : character.animations[a].channels)
        if (channel.path == AnimatedPath::kWeights && channel.node == static_cast<int>(n)) {
          const std::string& name = character.animations[a].name;
          animations += (animations.empty() ? "" : ", ") +
                        (name.empty() ? "#" + std::to_string(a) : "'" + name + "'");
          break;
        }
    std::printf("  node %zu %s: %zu target(s); animated by %s\n", n,
                node.name.empty() ? "(unnamed)" : ("'" + node.name + "'").c_str(),
                node.morph_weights.size(), animations.empty() ? "none" : animations.c_str());
    for (std::size_t k = 0; k < node.morph_weights.size(); ++k) {
      std::string deltas;
      if (part && k < part->mesh.morph_targets.size()) {
        const MorphTarget& target = part->mesh.morph_targets[k];
        deltas += target.positions.empty() ? "" : "P";
        deltas += target.normals.empty() ? "" : "N";
        deltas += target.tangents.empty() ? "" : "T";
      }
      const std::string& name =
          k < node.morph_target_names.size() ? node.morph_target_names[k] : "";
      std::printf("    #%-3zu %-24s %-4s weight %g\n", k, name.empty() ? "(unnamed)" : name.c_str(),
                  deltas.empty() ? "-" : deltas.c_str(), node.morph_weights[k]);
    }
  }
}

void print_info(const Character& character, const PreparedCharacter& prepared) {
  // Instances of one glTF mesh share its primitives: count each primitive once.
  std::map<std::pair<int, int>, std::size_t> primitives;  // (mesh, primitive) -> first part
  std::map<int, int> meshes;
  std::size_t vertices = 0, triangles = 0;
  for (std::size_t i = 0; i < character.parts.size(); ++i) {
    const Part& part = character.parts[i];
    const auto key = part.source_mesh < 0 ? std::make_pair(-1 - static_cast<int>(i), 0)
                                          : std::make_pair(part.source_mesh, part.source_primitive);
    if (!primitives.emplace(key, i).second) continue;
    meshes[key.first] = 1;
    vertices += part.mesh.positions.size();
    triangles += part.mesh.triangles.size();
  }
  std::printf("%-12s %s\n", "file", character.source.c_str());
  std::printf("%-12s %zu\n", "meshes", meshes.size());
  std::printf("%-12s %zu (%zu instanced in the scene)\n", "primitives", primitives.size(),
              character.parts.size());
  std::printf("%-12s %zu\n", "vertices", vertices);
  std::printf("%-12s %zu\n", "triangles", triangles);
  std::printf("%-12s %zu\n", "nodes", character.nodes.size());
  // Joint counts per skin, runs of equal counts as "10 x84".
  std::string joint_counts;
  for (std::size_t s = 0; s < character.skins.size();) {
    std::size_t run = 1;
    const std::size_t joints = character.skins[s].joints.size();
    while (s + run < character.skins.size() && character.skins[s + run].joints.size() == joints)
      ++run;
    joint_counts += (joint_counts.empty() ? "" : ", ") + std::to_string(joints);
    if (run > 2)
      joint_counts += " x" + std::to_string(run);
    else if (run == 2)
      joint_counts += ", " + std::to_string(joints);
    s += run;
  }
  std::printf("%-12s %zu%s%s%s\n", "skins", character.skins.size(),
              character.skins.empty() ? "" : " (joints: ", joint_counts.c_str(),
              character.skins.empty() ? "" : ")");
  // glTF specifies linear blend skinning; the other commands pose by --skinning.
  std::printf(
      "%-12s lbs (linear blend skinning, what glTF specifies; the default); dqs (dual "
      "quaternion skinning) with --skinning dqs\n",
      "skinning");
  const std::size_t normal_mapped = static_cast<std::size_t>(
      std::count_if(character.materials.begin(), character.materials.end(),
                    [](const Material& m) { return m.normal_texcoord >= 0; }));
  std::printf("%-12s %zu (%zu with a normal map)\n", "materials", character.materials.size(),
              normal_mapped);
  std::printf("%-12s %zu\n", "textures", character.textures.size());
  // Every extension the file names, required or not, and whether skinray reads it.
  std::string extensions;
  for (const FileExtension& e : character.extensions)
    extensions += (extensions.empty() ? "" : ", ") + e.name + " (" +
                  (e.required ? "required, " : "") + (e.supported ? "read" : "not read") + ")";
  std::printf("%-12s %s\n", "extensions", extensions.empty() ? "none" : extensions.c_str());
  std::printf("%-12s %zu\n", "animations", character.animations.size());
  for (std::size_t a = 0; a < character.animations.size(); ++a) {
    const Animation& animation = character.animations[a];
    std::printf("  #%-3zu %-24s %s\n", a,
                animation.name.empty() ? "(unnamed)" : animation.name.c_str(),
                clip_summary(animation).c_str());
  }

  print_morph_targets(character);
  std::size_t baked = 0, baked_slots = 0;
  std::string precision;
  for (const auto& [key, i] : primitives)
    if (const auto& b = character.parts[i].mesh.baked_exact) {
      ++baked;
      baked_slots = std::max(baked_slots, 4 * static_cast<std::size_t>(b->sets));
      precision = b->precision;
    }
  if (baked > 0)
    std::printf(
        "%-12s exact-normal data (skinray bake) in %zu primitive(s): %zu slots per vertex, "
        "gradients %s (stats --baked checks it)\n",
        "baked", baked, baked_slots, printable(precision).c_str());

  std::printf("\nprimitives (each once; after preparation):\n");
  std::printf("  %-28s %-10s %9s %9s %9s %5s %9s %9s %9s %-9s %s\n", "name", "source", "vertices",
              "welded", "triangles", "skin", "infl.file", "infl.used", "renormal.", "tangents",
              "normals");
  PrepareTotals totals;
  for (const auto& [key, i] : primitives) {
    const Part& part = character.parts[i];
    const PrepareReport& report = prepared.parts[i].report;
    totals.add(report);
    std::printf("  %-28s %-10s %9zu %9zu %9zu %5d %9d %9d %9zu %-9s %s\n", part.name.c_str(),
                part_source(part, i).c_str(), report.input_vertices, report.welded_groups,
                part.mesh.triangles.size(), part.skin, part.mesh.influences_per_vertex,
                report.influence_count, report.renormalized_weights, tangents_source(part),
                normals_source(part, report));
  }
  std::printf(
      "\npreparation: %zu vertices welded into %zu surface points; computed normals in "
      "%zu of %zu primitives; weights renormalized at %zu vertices; %zu zero-area "
      "triangles\n",
      totals.sum.input_vertices, totals.sum.welded_groups, totals.computed_normal_parts,
      primitives.size(), totals.sum.renormalized_weights, totals.sum.degenerate_triangles);
  if (totals.sum.degenerate_tangents > 0)
    std::printf(
        "tangents: %zu vertices have a tangent that is zero or along the normal: their frame is "
        "an arbitrary one in the tangent plane\n",
        totals.sum.degenerate_tangents);
  if (totals.flat_shaded_parts > 0)
    std::printf(
        "flat shading: %zu primitive(s) without NORMAL are flat shaded, as glTF 2.0 requires "
        "(every method gives the face normal there; --smooth-missing-normals welds and smooths "
        "them instead)\n",
        totals.flat_shaded_parts);
  if (!character.notes.empty()) {
    std::printf("\nnotes:\n");
    for (const std::string& note : character.notes) std::printf("  %s\n", note.c_str());
  }
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* command = app.add_subcommand(
      "info",
      "Meshes, primitives, vertex and triangle counts, skins, animations, and what loading\n"
      "and preparation welded, computed or ignored.");
  command->add_option("MODEL", options->model, "glTF 2.0 file (.gltf or .glb)")
      ->check(CLI::ExistingFile);
  command->add_option("--scene", options->scene, "a built-in character instead of a file")
      ->excludes(command->get_option("MODEL"));
  command
      ->add_option("--resolution", options->resolution,
                   "built-in character: segments around the circumference")
      ->check(CLI::Range(3, 1024));
  add_smooth_missing_normals_flag(*command, options->smooth_missing_normals);
  add_model_load_options(*command, options->allow_outside_uris, options->max_input_bytes);
  command->callback([options] {
    Character character;
    if (!options->model.empty()) {
      // Textures are checked (format, size, budget), not decoded: info draws nothing.
      GltfLoadOptions load =
          gltf_load_options(options->allow_outside_uris, options->max_input_bytes);
      load.decode_texture_pixels = false;
      character = load_gltf(options->model, load);
    } else
      character = make_builtin_character(
          options->scene.empty() ? std::string(kDefaultBuiltinCharacter) : options->scene,
          options->resolution > 0 ? options->resolution : kDefaultBuiltinResolution);
    PrepareOptions prepare_options;
    prepare_options.smooth_missing_normals = options->smooth_missing_normals;
    const PreparedCharacter prepared = prepare_character(character, prepare_options);
    print_info(character, prepared);
  });
}

}  // namespace skinray::cli
