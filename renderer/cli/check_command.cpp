// skinray check: regression tests for characters. Every case of a SPEC file is rendered and
// compared with its expected image as idiff compares (renderer/images/image_compare.h).
#include <cstdio>
#include <memory>
#include <string>

#include "renderer/check_run.h"
#include "renderer/check_spec.h"
#include "renderer/cli/character_options.h"
#include "renderer/cli/commands.h"
#include "renderer/cli/junit_report.h"
#include "renderer/cli/render_options.h"
#include "scenes/atomic_file.h"
#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"
#include "skinning/base/timer.h"

namespace skinray::cli {

namespace {

namespace fs = std::filesystem;

struct CheckCommand {
  std::string spec;
  bool update = false;
  std::string junit;
  std::string out;  // empty: check_output beside the SPEC
  std::string models;
  ProcessOptions process;
  SkinningModel skinning = SkinningModel::kLinearBlend;  // of cases without a "skinning" key
  bool quiet = false;
  int max_spec_mb = 16;
  bool allow_outside_paths = false;
};

void run_check_command(const CheckCommand& options) {
  const Timer wall;
  const CheckSpec spec = read_check_spec(
      options.spec, options.models.empty() ? std::nullopt : std::optional<fs::path>(options.models),
      options.skinning,
      {.max_spec_bytes = std::size_t(options.max_spec_mb) << 20,
       .allow_outside_paths = options.allow_outside_paths});
  if (!options.junit.empty()) const AtomicOutput probe(options.junit);  // fails before the work
  const fs::path spec_folder = fs::path(options.spec).parent_path();
  const fs::path out = options.out.empty() ? spec_folder / "check_output" : fs::path(options.out);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw InputError("--out " + out.string() + ": is not a folder");
  const auto threads = limit_threads(options.process.threads);
  int failed = 0, updated = 0;
  // Each case's line as soon as it is known, flushed: a killed run keeps what it printed.
  const auto print_case = [&](const CaseResult& r) {
    // Linear blend skinning is the default (glTF's); any other model is named.
    const std::string skinning =
        r.skinning.empty() || r.skinning == "lbs" ? "" : " [" + r.skinning + "]";
    std::printf("%s %s%s: %s\n",
                r.updated  ? "UPDATED"
                : r.passed ? "PASS"
                           : "FAIL",
                r.name.c_str(), skinning.c_str(), printable(r.message).c_str());
    std::fflush(stdout);
    failed += r.passed ? 0 : 1;
    updated += r.updated ? 1 : 0;
  };
  const std::vector<CaseResult> results =
      run_check(spec, {.update = options.update,
                       .max_memory_bytes = options.process.max_memory_bytes(),
                       .out = out,
                       .on_case = print_case,
                       .on_loaded = load_warning_printer(options.quiet)});
  if (!options.junit.empty()) {
    const std::string xml = junit_xml(fs::path(options.spec).stem().string(), results);
    write_file_atomically(options.junit, bytes_of(xml));
  }
  std::printf(
      "%zu cases: %zu passed, %d failed%s in %.2f s\n", results.size(), results.size() - failed,
      failed,
      options.update ? (", " + std::to_string(updated) + " expected images updated").c_str() : "",
      wall.seconds());
  std::fflush(stdout);
  if (failed > 0)
    throw ChecksFailed(std::to_string(failed) + " of " + std::to_string(results.size()) +
                       " cases failed");
}

}  // namespace

void add_check_command(CLI::App& app) {
  auto options = std::make_shared<CheckCommand>();
  CLI::App* command = app.add_subcommand(
      "check",
      "Render every case of a SPEC file and compare it with its expected image (idiff's fail, "
      "failpercent, hardfail); exit 0 when all pass, 1 when any fails, 2 for bad input");
  command->add_option("SPEC", options->spec, "the SPEC file (JSON; see the README)")->required();
  command->add_flag("--update", options->update,
                    "write the render as the expected image of every case that is missing or "
                    "fails, and say which");
  command->add_option("--junit", options->junit, "also write a JUnit XML report to this file");
  command->add_option("--out", options->out,
                      "folder for a failed case's render, amplified difference and side-by-side "
                      "(default: check_output in the SPEC's folder)");
  command->add_option("--models", options->models,
                      "resolve the SPEC's model paths in this folder (instead of its "
                      "model_folder)");
  command->add_option("--max-spec-mb", options->max_spec_mb, "refuse a larger SPEC file (MB)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  command->add_flag("--allow-outside-paths", options->allow_outside_paths,
                    "let the SPEC's expected images and models lie outside its folder and its "
                    "model folder (default: refused, naming the key)");
  add_process_options(*command, options->process);
  add_quiet_flag(*command, options->quiet);
  command
      ->add_option_function<std::string>(
          "--skinning",
          [options](const std::string& text) {
            options->skinning = parse_skinning_list(text, "--skinning " + text, false).front();
          },
          "skinning model of the cases without a \"skinning\" key: lbs (default, what glTF "
          "specifies) or dqs; results of cases not under lbs name their model")
      ->type_name("lbs|dqs");
  command->callback([options] { run_check_command(*options); });
}

}  // namespace skinray::cli
