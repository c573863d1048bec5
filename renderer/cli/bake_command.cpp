// skinray bake: the model written back with the exact method's data for an engine's shader
// (scenes/gltf_bake.h; skinning/shaders/ and the README's "Exact normals in an engine").
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "scenes/atomic_file.h"
#include "scenes/builtin_characters.h"
#include "scenes/builtin_gltf.h"
#include "scenes/gltf_bake.h"
#include "scenes/gltf_loader.h"
#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"
#include "skinning/posing.h"

namespace skinray::cli {

namespace {

// A private folder (mkdtemp, mode 0700) removed with the object.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string name = (std::filesystem::temp_directory_path() / "skinray-bake-XXXXXX").string();
    if (!::mkdtemp(name.data())) throw InputError("cannot make the folder " + name);
    path_ = name;
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct BakeCommandOptions {
  std::string model, scene, out, precision = "float", skinning = "lbs";
  int resolution = 0;
  bool ignore_morphs = false, quiet = false, allow_outside_uris = false, bumps = false;
  std::size_t max_input_bytes = std::size_t{1024} << 20;
};

void run_bake(const BakeCommandOptions& options) {
  BakeOptions bake;
  bake.precision = parse_bake_precision(options.precision);
  bake.ignore_morphs = options.ignore_morphs;
  if (options.skinning != "lbs")
    throw InputError("--skinning " + printable(options.skinning) +
                     ": bake writes linear blend skinning's exact data (what glTF specifies and "
                     "engines run); dual quaternion skinning has no baked form");
  const std::filesystem::path out(options.out);
  check_bake_output(out);
  const AtomicOutput probe(out);  // a missing or unwritable folder is refused before any work
  // A built-in is written as glTF first (scenes/builtin_gltf.h), into a private folder that
  // goes with this scope, and baked from there like any file.
  std::optional<TemporaryFolder> folder;
  std::filesystem::path model = options.model;
  if (model.empty()) {
    const std::string name =
        options.scene.empty() ? std::string(kDefaultBuiltinCharacter) : options.scene;
    const Character builtin = make_builtin_character(
        name, options.resolution > 0 ? options.resolution : kDefaultBuiltinResolution,
        {.bumps = options.bumps});
    std::string text;
    try {
      text = builtin_to_gltf(builtin).gltf_text();
    } catch (const std::runtime_error& e) {
      throw InputError("built-in character '" + name + "': " + e.what());
    }
    bake.label = "built-in " + name;
    folder.emplace();
    model = folder->path() / (name + ".gltf");
    AtomicOutput file(model);
    file.write({reinterpret_cast<const unsigned char*>(text.data()), text.size()});
    file.commit();
  }
  GltfLoadOptions load = gltf_load_options(options.allow_outside_uris, options.max_input_bytes);
  load.load_textures = false;
  load.decode_texture_pixels = false;
  load.tangents = TangentGeneration::kNone;  // every part keeps the file's vertices
  LoadedCharacter loaded;
  loaded.character = load_gltf(model, load);
  print_load_warnings(loaded, options.quiet);
  const PreparedCharacter prepared = prepare_character(loaded.character);
  const BakeReport report = bake_gltf(model, loaded.character, prepared, out, bake);
  std::printf(
      "%s: %zu primitive(s), %zu vertices, up to %d influences per vertex (the zero-weight "
      "bones of the one-ring included), gradients %s; %zu bytes appended",
      printable(options.out).c_str(), report.primitives, report.vertices, report.influences,
      bake_precision_name(bake.precision), report.bytes);
  if (report.skipped_primitives > 0)
    std::printf("; %zu unskinned or flat primitive(s) left as they were",
                report.skipped_primitives);
  std::printf("\n");
  if (report.capped_vertices > 0)
    std::printf(
        "cap: %zu vertices had longer influence lists than %d: zero-weight entries dropped first "
        "(largest dropped |gradient| %.4g)\n",
        report.capped_vertices, kMaxInfluences, report.dropped_gradient_max);
  if (report.morph_primitives > 0)
    std::printf("morph targets ignored: the data is the skin's exact term alone (extras say so)\n");
}

}  // namespace

void add_bake_command(CLI::App& app) {
  auto options = std::make_shared<BakeCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "bake",
      "Write MODEL back with the exact method's data for an engine's vertex shader: per\n"
      "influence the joints, weights and two gradient scalars as glTF attributes _EXACT_*\n"
      "(every engine ignores them unless asked), and the NORMAL they were made with; the rest\n"
      "of the file is kept byte for byte (README: \"Exact normals in an engine\").");
  command->add_option("MODEL", options->model, "glTF 2.0 file (.gltf or .glb)")
      ->check(CLI::ExistingFile);
  command
      ->add_option("--scene", options->scene,
                   "a built-in character instead of a file, written as glTF with its data (so "
                   "that a test needs no model); default " +
                       std::string(kDefaultBuiltinCharacter))
      ->excludes(command->get_option("MODEL"));
  command
      ->add_option("--resolution", options->resolution,
                   "built-in character: segments around the circumference")
      ->check(CLI::Range(3, 1024));
  command
      ->add_flag("--bumps", options->bumps,
                 "built-in character: with its texture coordinates and tangents (the bumps' "
                 "frame; the file gets no normal map)")
      ->excludes(command->get_option("MODEL"));
  command->add_option("-o,--out", options->out, "output file, .glb or .gltf")->required();
  command
      ->add_option("--precision", options->precision,
                   "the gradient scalars: float, or snorm16 / snorm8 (normalized integers times "
                   "the primitive's extras.skinray_exact.gradient_scale)")
      ->type_name("float|snorm16|snorm8")
      ->default_str("float");
  command->add_flag("--ignore-morphs", options->ignore_morphs,
                    "bake a file with morph targets anyway: the data is then the skin's exact "
                    "term alone, and the file's extras say so");
  command->add_option("--skinning", options->skinning, "lbs only (dqs is refused)")
      ->type_name("lbs");
  add_model_load_options(*command, options->allow_outside_uris, options->max_input_bytes);
  add_quiet_flag(*command, options->quiet);
  command->callback([options] { run_bake(*options); });
}

}  // namespace skinray::cli
