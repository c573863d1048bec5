#include "renderer/cli/character_options.h"

#include <cstdio>

#include <limits>
#include <string>

#include "scenes/builtin_characters.h"
#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"
#include "skinning/character.h"
#include "skinning/normal_methods.h"

namespace skinray::cli {

void add_character_options(CLI::App& command, CharacterRequest& options, bool with_time,
                           bool several_skinnings) {
  command.add_option("MODEL", options.model, "glTF 2.0 file (.gltf or .glb); none: built-in")
      ->check(CLI::ExistingFile);
  std::string names;
  for (const std::string& n : builtin_character_names()) names += (names.empty() ? "" : ", ") + n;
  command
      .add_option(
          "--scene", options.scene,
          "built-in character (" + names + "); default " + std::string(kDefaultBuiltinCharacter))
      ->excludes(command.get_option("MODEL"));
  command
      .add_option("--resolution", options.resolution,
                  "built-in character: segments around the circumference (16..128)")
      ->check(CLI::Range(3, 1024));
  command
      .add_flag("--bumps", options.bumps,
                "built-in character: with a normal map of small rings and ridges (baked from a "
                "displacement in its tangent frame)")
      ->excludes(command.get_option("MODEL"));
  command.add_option("--anim", options.anim, "animation index or name (default: the first)");
  if (with_time)
    command
        .add_option_function<std::string>(
            "--time",
            [&options](const std::string& text) {
              try {
                parse_time(text, options, "--time");
              } catch (const InputError& e) {
                throw CLI::ValidationError(e.what());
              }
            },
            "seconds into the animation, 0 to its last key (glTF: each channel holds its first "
            "key before it), or worst (default: the time of the largest area-weighted error of "
            "the first approximation against exact, eq2 or rotation, searched over that range) "
            "or bent (the most bent pose)")
        ->type_name("worst|bent|SECONDS");
  command
      .add_option_function<std::vector<std::string>>(
          "--morph",
          [&options](const std::vector<std::string>& texts) {
            try {
              for (const std::string& text : texts)
                options.morphs.push_back(parse_morph_setting(text, "--morph"));
            } catch (const InputError& e) {
              throw CLI::ValidationError(e.what());
            }
          },
          "a morph target's weight, over the file's and the animation's (repeatable): NAME is "
          "the target's name (skinray info lists them) or index, on every mesh that has it")
      ->type_name("NAME=W");
  add_smooth_missing_normals_flag(command, options.smooth_missing_normals);
  add_model_load_options(command, options.allow_outside_uris, options.max_input_bytes);
  command
      .add_option_function<std::string>(
          "--skinning",
          [&options, several_skinnings](const std::string& text) {
            options.skinnings = parse_skinning_list(text, "--skinning " + text, several_skinnings);
          },
          std::string(several_skinnings
                          ? "skinning model(s), comma-separated for one row each (lbs,dqs): "
                          : "skinning model: ") +
              "lbs (linear blend skinning, what glTF specifies; methods " +
              method_list(SkinningModel::kLinearBlend) +
              ") or dqs (dual quaternion skinning; methods " +
              method_list(SkinningModel::kDualQuaternion) + "); default lbs")
      ->type_name(several_skinnings ? "lbs|dqs[,...]" : "lbs|dqs");
}

void add_smooth_missing_normals_flag(CLI::App& command, bool& smooth_missing_normals) {
  command.add_flag("--smooth-missing-normals", smooth_missing_normals,
                   "primitives without NORMAL: weld and smooth them (as before) instead of the "
                   "flat shading glTF 2.0 requires");
}

void add_model_load_options(CLI::App& command, bool& allow_outside_uris,
                            std::size_t& max_input_bytes) {
  command.add_flag("--allow-outside-uris", allow_outside_uris,
                   "let the model's buffer and image URIs name files outside its folder "
                   "(absolute paths, '..', links); refused by default");
  command
      .add_option_function<int>(
          "--max-input-mb",
          [&max_input_bytes](int mb) { max_input_bytes = static_cast<std::size_t>(mb) << 20; },
          "most decoded accessor and texture data a model may produce, in MB; checked before "
          "decoding (default 1024)")
      ->check(CLI::Range(1, std::numeric_limits<int>::max()));
}

void add_reference_options(CLI::App& command, ReferenceOptions& options) {
  command
      .add_option("--reference", options.reference,
                  "what the methods are measured against: exact (the model's exact normal), "
                  "recomputed (the posed mesh's face normals) or limit (the normal of the posed "
                  "Loop limit surface of the rest mesh, OpenSubdiv: a smooth truth on coarse "
                  "meshes; adds vs_limit to the JSON)")
      ->type_name("exact|recomputed|limit")
      ->default_str("exact");
  command
      .add_option("--rest-normals", options.rest_normals,
                  "the rest normals the methods start from: authored (the file's) or limit (the "
                  "limit surface's, so that at the bind pose every method equals the limit "
                  "reference); default limit with --reference limit, else authored")
      ->type_name("authored|limit");
  command.add_flag("--no-limit-creases", options.no_limit_creases,
                   "the limit surface is smooth over the hard edges of the authored normals too "
                   "(by default they are infinitely sharp creases, and their vertices are left "
                   "out of vs_limit): for faceted models whose split normals are a style");
}

void add_quiet_flag(CLI::App& command, bool& quiet) {
  command.add_flag("--quiet", quiet,
                   "no load warnings on stderr (what the file holds that skinray ignores or cannot "
                   "read; its JSON still lists them)");
}

std::function<void(const LoadedCharacter&)> load_warning_printer(bool quiet) {
  return [quiet](const LoadedCharacter& loaded) { print_load_warnings(loaded, quiet); };
}

void print_load_warnings(const LoadedCharacter& loaded, bool quiet) {
  if (quiet) return;
  for (const std::string& warning : load_warnings(loaded.character))
    std::fprintf(stderr, "skinray: warning: %s: %s\n", printable(loaded.character.source).c_str(),
                 warning.c_str());  // the loader made its notes printable
}

}  // namespace skinray::cli
