#include "renderer/cli/character_options.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "scenes/builtin_characters.h"
#include "skinning/animation.h"
#include "skinning/posing.h"

namespace skinray::cli {

void add_character_options(CLI::App& command, CharacterOptions& options, bool with_time,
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
    command.add_option("--time", options.time,
                       "seconds into the animation (default: the most bent pose)");
  add_smooth_missing_normals_flag(command, options.smooth_missing_normals);
  add_model_load_options(command, options.allow_outside_uris, options.max_input_mb);
  command
      .add_option_function<std::string>(
          "--skinning",
          [&options, several_skinnings](const std::string& text) {
            options.skinnings = parse_skinning_option(text, several_skinnings);
            options.skinning = options.skinnings.front();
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

std::string skinning_choices() {
  return std::string(skinning_name(SkinningModel::kLinearBlend)) + ", " +
         std::string(skinning_name(SkinningModel::kDualQuaternion));
}

std::vector<std::string> comma_separated(const std::string& text) {
  std::vector<std::string> items;
  for (std::size_t begin = 0;;) {
    const std::size_t end = text.find(',', begin);
    items.push_back(text.substr(begin, end == std::string::npos ? end : end - begin));
    if (end == std::string::npos) return items;
    begin = end + 1;
  }
}

std::vector<SkinningModel> skinning_models(const std::vector<std::string>& names,
                                           const std::string& what, bool several) {
  std::vector<SkinningModel> models;
  if (names.empty()) throw InputError(what + ": no skinning (one of " + skinning_choices() + ")");
  for (const std::string& name : names) {
    const std::optional<SkinningModel> model = parse_skinning(name);
    if (!model)
      throw InputError(what + ": unknown skinning '" + name + "' (one of " + skinning_choices() +
                       (several ? ", or a list of them" : "") + ")");
    if (std::find(models.begin(), models.end(), *model) != models.end())
      throw InputError(what + ": " + name + " is given twice (choices: " + skinning_choices() +
                       ")");
    models.push_back(*model);
  }
  return models;
}

std::vector<SkinningModel> parse_skinning_option(const std::string& text, bool several) {
  const std::vector<SkinningModel> models =
      skinning_models(comma_separated(text), "--skinning " + text, several);
  if (models.size() > 1 && !several)
    throw InputError("--skinning " + text + ": this command takes one skinning (one of " +
                     skinning_choices() + "); only compare takes a list such as lbs,dqs");
  return models;
}

std::string skinning_title_note(SkinningModel skinning) {
  if (skinning == SkinningModel::kLinearBlend) return "";
  return "   " + std::string(skinning_description(skinning));
}

void add_smooth_missing_normals_flag(CLI::App& command, bool& smooth_missing_normals) {
  command.add_flag("--smooth-missing-normals", smooth_missing_normals,
                   "primitives without NORMAL: weld and smooth them (as before) instead of the "
                   "flat shading glTF 2.0 requires");
}
void add_model_load_options(CLI::App& command, bool& allow_outside_uris, int& max_input_mb) {
  command.add_flag("--allow-outside-uris", allow_outside_uris,
                   "let the model's buffer and image URIs name files outside its folder "
                   "(absolute paths, '..', links); refused by default");
  command
      .add_option("--max-input-mb", max_input_mb,
                  "most decoded accessor and texture data a model may produce, in MB; checked "
                  "before decoding (default 1024)")
      ->check(CLI::Range(1, std::numeric_limits<int>::max()));
}

GltfLoadOptions gltf_load_options(bool allow_outside_uris, int max_input_mb) {
  GltfLoadOptions options;
  options.allow_outside_uris = allow_outside_uris;
  options.max_input_bytes = static_cast<std::size_t>(max_input_mb) << 20;
  return options;
}

namespace {

int resolve_animation(const Character& character, const std::string& anim) {
  if (character.animations.empty()) {
    if (!anim.empty())
      throw InputError(character.source + ": --anim " + anim + ": the file has no animations");
    return -1;
  }
  if (anim.empty()) return 0;
  for (std::size_t i = 0; i < character.animations.size(); ++i)
    if (character.animations[i].name == anim) return static_cast<int>(i);
  char* end = nullptr;
  const long index = std::strtol(anim.c_str(), &end, 10);
  if (end != anim.c_str() && *end == '\0' && index >= 0 &&
      index < static_cast<long>(character.animations.size()))
    return static_cast<int>(index);
  std::ostringstream message;
  message << character.source << ": no animation '" << anim << "'; it has";
  for (std::size_t i = 0; i < character.animations.size(); ++i)
    message << (i ? ", " : " ") << i << " '" << character.animations[i].name << "'";
  throw InputError(message.str());
}

}  // namespace

LoadedCharacter load_character(const CharacterOptions& options) {
  LoadedCharacter loaded;
  if (!options.model.empty()) {
    GltfLoadOptions load = gltf_load_options(options.allow_outside_uris, options.max_input_mb);
    load.load_textures = options.textures;
    load.load_base_color_textures = options.base_color_textures;
    if (options.all_tangents) load.tangents = TangentGeneration::kTextured;
    loaded.character = load_gltf(options.model, load);
    loaded.label = std::filesystem::path(options.model).filename().string();
  } else {
    const std::string name =
        options.scene.empty() ? std::string(kDefaultBuiltinCharacter) : options.scene;
    loaded.character = make_builtin_character(
        name, options.resolution > 0 ? options.resolution : kDefaultBuiltinResolution,
        {.bumps = options.bumps});
    loaded.label = name;
  }
  loaded.prepare_options.smooth_missing_normals = options.smooth_missing_normals;
  loaded.skinning = options.skinning;
  unweld_flat_shaded_parts(loaded.character, loaded.prepare_options);
  const Character& character = loaded.character;
  loaded.animation = resolve_animation(character, options.anim);
  if (loaded.animation < 0) {
    loaded.animation_label = "(none)";
    if (options.time && *options.time != 0.0)
      throw InputError(character.source + ": --time given but there is no animation");
    return loaded;
  }
  const Animation& animation = character.animations[loaded.animation];
  loaded.animation_label =
      animation.name.empty() ? "#" + std::to_string(loaded.animation) : animation.name;
  if (options.time) {
    if (!std::isfinite(*options.time))
      throw InputError("--time must be a finite number of seconds");
    // Key times are floats: allow their rounding at the ends.
    const double slack = 1e-6 * std::max(1.0, std::abs(animation.end_time()));
    if (*options.time < animation.start_time() - slack ||
        *options.time > animation.end_time() + slack) {
      std::ostringstream message;
      message << character.source << ": --time " << *options.time << " is outside animation '"
              << loaded.animation_label << "' (" << animation.start_time() << " to "
              << animation.end_time() << " s)";
      throw InputError(message.str());
    }
    loaded.time = *options.time;
  } else if (character.showcase_time && (options.anim.empty() || loaded.animation == 0)) {
    loaded.time = *character.showcase_time;
  } else {
    loaded.time = most_bent_time(character, loaded.animation);
  }
  return loaded;
}

std::string missing_normals_note(const LoadedCharacter& loaded, const PreparedCharacter& prepared) {
  const std::size_t flat = prepared.flat_shaded_parts();
  if (flat > 0)
    return "   " + std::to_string(flat) + (flat == 1 ? " part" : " parts") +
           " flat-shaded (no NORMAL, glTF 2.0)";
  const bool any_missing = std::any_of(
      loaded.character.parts.begin(), loaded.character.parts.end(),
      [](const Part& part) { return part.source_mesh >= 0 && part.mesh.normals.empty(); });
  return any_missing && loaded.prepare_options.smooth_missing_normals
             ? "   missing normals smoothed (--smooth-missing-normals)"
             : "";
}

std::string method_list(SkinningModel skinning) {
  std::string names;
  for (NormalMethod m : skinning_methods(skinning))
    names += (names.empty() ? "" : ", ") + std::string(method_name(m));
  return names;
}

NormalMethod method_option(const std::string& name, const char* option, SkinningModel skinning) {
  const SkinningModel other = skinning == SkinningModel::kLinearBlend
                                  ? SkinningModel::kDualQuaternion
                                  : SkinningModel::kLinearBlend;
  const std::optional<NormalMethod> method = parse_method(name);
  if (method && skinning_has_method(skinning, *method)) return *method;
  if (method && skinning_has_method(other, *method))
    throw InputError(
        std::string(option) + " " + name + ": a " + std::string(skinning_description(other)) +
        " method (--skinning " + std::string(skinning_name(other)) + "); under --skinning " +
        std::string(skinning_name(skinning)) + " the methods are " + method_list(skinning));
  throw InputError(std::string(option) + " " + name + ": unknown method (one of " +
                   method_list(skinning) + "; with --skinning " +
                   std::string(skinning_name(other)) + ": " + method_list(other) + ")");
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

Reference parse_reference(const ReferenceOptions& options) {
  Reference reference;
  const std::optional<NormalMethod> method = parse_method(options.reference);
  if (!method || (*method != NormalMethod::kExact && *method != NormalMethod::kRecomputed &&
                  *method != NormalMethod::kLimit))
    throw InputError("--reference " + options.reference +
                     ": unknown reference (one of exact, recomputed, limit)");
  reference.method = *method;
  const std::string& rest = options.rest_normals;
  if (!rest.empty() && rest != "authored" && rest != "limit")
    throw InputError("--rest-normals " + rest + ": unknown choice (authored or limit)");
  const bool limit_rest = rest.empty() ? reference.method == NormalMethod::kLimit : rest == "limit";
  reference.rest_normals = limit_rest ? RestNormals::kLimit : RestNormals::kAuthored;
  reference.limit.hard_edge_creases = !options.no_limit_creases;
  if (options.no_limit_creases && !reference.needs_limit())
    throw InputError(
        "--no-limit-creases: there is no limit surface without --reference limit or "
        "--rest-normals limit");
  return reference;
}

PreparedCharacter prepare_for_reference(const LoadedCharacter& loaded, const Reference& reference) {
  if (!reference.needs_limit()) return prepare_character(loaded.character, loaded.prepare_options);
  return prepare_character_with_limit(loaded.character, loaded.prepare_options,
                                      reference.rest_normals, reference.limit);
}

std::vector<NormalMethod> methods_with_reference(std::span<const NormalMethod> methods,
                                                 const Reference& reference) {
  std::vector<NormalMethod> out(methods.begin(), methods.end());
  for (NormalMethod m : {NormalMethod::kExact, reference.method})
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  // Built for the rest normals alone, the limit is measured against too.
  if (reference.needs_limit() &&
      std::find(out.begin(), out.end(), NormalMethod::kLimit) == out.end())
    out.push_back(NormalMethod::kLimit);
  return out;
}

std::string reference_flags(const Reference& reference) {
  std::string flags;
  if (reference.method != NormalMethod::kExact)
    flags += " --reference " + std::string(method_name(reference.method));
  const RestNormals implied =
      reference.method == NormalMethod::kLimit ? RestNormals::kLimit : RestNormals::kAuthored;
  if (reference.rest_normals != implied)
    flags += reference.rest_normals == RestNormals::kLimit ? " --rest-normals limit"
                                                           : " --rest-normals authored";
  if (reference.needs_limit() && !reference.limit.hard_edge_creases) flags += " --no-limit-creases";
  return flags;
}

std::string reference_note(const Reference& reference) {
  std::string note;
  if (reference.method == NormalMethod::kRecomputed)
    note = "   errors against the posed mesh's face normals";
  else if (reference.method == NormalMethod::kLimit)
    note = "   errors against the posed limit surface";
  if (reference.rest_normals == RestNormals::kLimit)
    note += note.empty() ? "   rest normals: limit surface" : " (rest normals: limit)";
  return note;
}

}  // namespace skinray::cli
