#include "renderer/cli/name_suggestions.h"

#include <algorithm>
#include <string_view>

#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"

namespace skinray::cli {

namespace {

// Optimal string alignment: Levenshtein's edits plus the swap of two neighbours ("foucs").
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1] ? 1 : 0)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string joined(const std::vector<std::string>& names, const std::string& prefix) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + prefix + name;
  return text;
}

}  // namespace

std::string closest_name(const std::string& word, const std::vector<std::string>& candidates) {
  const std::size_t allowed = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  std::string best;
  std::size_t best_distance = allowed + 1;
  for (const std::string& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (d < best_distance) best = candidate, best_distance = d;
  }
  return best;
}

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
