// Messages a person understands: a misspelled command or option is refused before anything
// runs, naming it and suggesting the closest name.
#include <gtest/gtest.h>

#include <string>

#include "renderer/cli/name_suggestions.h"
#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

TEST(MessagesCli, AMisspelledCommandOrOptionSuggestsTheClosest) {
  const auto folder = fresh_test_folder();
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"compar", "unknown command 'compar'; did you mean compare?"},
      {"rendr --scene arm", "unknown command 'rendr'; did you mean render?"},
      {"frobnicate", "unknown command 'frobnicate' (the commands: info, stats, pose, render"},
      {"compare --foucs none", "compare: unknown option --foucs; did you mean --focus?"},
      {"stats --jsn", "stats: unknown option --jsn; did you mean --json?"},
      {"report --turntable-frams=3", "did you mean --turntable-frames?"},
      {"compare --zzzzzz", "compare: unknown option --zzzzzz (see skinray compare --help)"},
  };
  for (const auto& c : cases) {
    const CliRun run = run_skinray(c.arguments + " -o " + (folder / "x.png").string());
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.all();
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.arguments << "\n" << run.err;
  }
  EXPECT_EQ(files_in(folder), std::vector<std::string>{}) << "nothing written";
  // Known names, values that look like options after "--", and short options pass.
  EXPECT_EQ(run_skinray("stats --scene arm --resolution=16 --json").exit_code, 0);
  EXPECT_EQ(run_skinray("--help").exit_code, 0);
}

TEST(MessagesCli, ClosestNameIsWithinAThirdOfTheWord) {
  using cli::closest_name;
  const std::vector<std::string> names = {"focus", "facing", "format", "json"};
  EXPECT_EQ(closest_name("foucs", names), "focus");  // a swap is one edit
  EXPECT_EQ(closest_name("focsu", names), "focus");
  EXPECT_EQ(closest_name("jsn", names), "json");  // 3 letters: one edit allowed
  EXPECT_EQ(closest_name("xyz", names), "");
  EXPECT_EQ(closest_name("facin", names), "facing");
  EXPECT_EQ(closest_name("", names), "");
}

}  // namespace
}  // namespace skinray::test
