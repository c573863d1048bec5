#include "renderer/cli/name_suggestions.h"

#include <algorithm>
#include <string_view>

#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"
#include "skinning/name_match.h"

namespace skinray::cli {

namespace {

std::string joined(const std::vector<std::string>& names, const std::string& prefix) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + prefix + name;
  return text;
}

}  // namespace

void check_command_line_names(CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2) return;
  const std::string first = argv[1];
  if (first.empty() || first[0] == '-') return;  // --help, --version: CLI11's
  std::vector<std::string> commands;
  for (const CLI::App* command : app.get_subcommands({})) commands.push_back(command->get_name());
  CLI::App* command = nullptr;
  for (CLI::App* c : app.get_subcommands({}))
    if (c->get_name() == first) command = c;
  if (!command) {
    const std::string near = closest_name(first, commands);
    throw InputError("unknown command '" + printable(first) + "'" +
                     (near.empty() ? "" : "; did you mean " + near + "?") +
                     " (the commands: " + joined(commands, "") + ")");
  }
  std::vector<std::string> options = {"help"};
  for (const CLI::Option* option : command->get_options())
    for (const std::string& name : option->get_lnames()) options.push_back(name);
  for (int i = 2; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") break;  // positional arguments from here on
    if (arg.size() < 3 || !arg.starts_with("--")) continue;
    const std::string name(arg.substr(
        2, arg.find('=') == std::string_view::npos ? std::string_view::npos : arg.find('=') - 2));
    if (std::find(options.begin(), options.end(), name) != options.end()) continue;
    const std::string near = closest_name(name, options);
    throw InputError(first + ": unknown option --" + printable(name) +
                     (near.empty() ? "" : "; did you mean --" + near + "?") + " (see skinray " +
                     first + " --help)");
  }
}

}  // namespace skinray::cli
