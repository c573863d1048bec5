// skinray pose: the posed mesh, with one method's normals, as a PLY or OBJ file.
#include <array>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/parallel.h"
#include "scenes/mesh_export.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

struct PoseOptions {
  CharacterOptions character;
  std::string method;
  std::string out;
};

void run_pose(const PoseOptions& options) {
  // Check what needs no loading first, so that a typo fails fast.
  const SkinningModel skinning = options.character.skinning;
  const NormalMethod method = method_option(options.method, "--method", skinning);
  if (!mesh_format_for(options.out))
    throw InputError(options.out + ": unknown mesh format (use .ply or .obj)");

  CharacterOptions character_options = options.character;
  character_options.textures = false;  // a mesh file holds no texture: none is decoded
  const LoadedCharacter loaded = load_character(character_options);
  const Character& character = loaded.character;
  const PreparedCharacter prepared = prepare_character(character, loaded.prepare_options);
  const std::array<NormalMethod, 1> methods = {method};
  const PosedCharacter posed =
      pose_at(prepared, loaded.animation, loaded.time, methods, tbb_ranges(), skinning);
  const std::vector<MeshExportPart> parts = posed_mesh_parts(character, posed, method);

  std::ostringstream comment;
  comment << "skinray pose " << loaded.label << " animation " << loaded.animation_label << " time "
          << loaded.time << " s, skinning: " << skinning_name(skinning)
          << ", normals: " << method_name(method);
  write_mesh_file(options.out, parts, comment.str());

  std::size_t vertices = 0, triangles = 0;
  for (const MeshExportPart& part : parts) {
    vertices += part.positions->size();
    triangles += part.triangles.size();
  }
  std::printf(
      "%s: %zu parts, %zu vertices, %zu triangles (%s, animation %s at %.4g s, "
      "%s skinning, %s normals; %zu fallback vertices)\n",
      options.out.c_str(), parts.size(), vertices, triangles, loaded.label.c_str(),
      loaded.animation_label.c_str(), loaded.time, std::string(skinning_name(skinning)).c_str(),
      std::string(method_name(method)).c_str(), posed.fallback_vertices[method_index(method)]);
}

}  // namespace

void add_pose_command(CLI::App& app) {
  auto options = std::make_shared<PoseOptions>();
  CLI::App* command = app.add_subcommand(
      "pose",
      "Write the posed mesh in world space with one method's normals: binary PLY (one vertex\n"
      "and face list for the whole scene) or OBJ (one group per primitive).");
  add_character_options(*command, options->character);
  command
      ->add_option("--method", options->method,
                   "normal method: " + method_list(SkinningModel::kLinearBlend) +
                       "; with --skinning dqs: " + method_list(SkinningModel::kDualQuaternion))
      ->required();
  command->add_option("--out", options->out, "output file, .ply or .obj")->required();
  command->callback([options] { run_pose(*options); });
}

}  // namespace skinray::cli
