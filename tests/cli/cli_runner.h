// Runs the skinray executable as a user does, and returns what a test checks: exit code,
// standard output and error, peak memory, and the files a folder holds afterwards. Every
// command-line test uses this one helper.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace skinray::test {

// The skinray binary of this build.
std::filesystem::path skinray_binary();

struct CliOptions {
  // Standard output goes to this file (created or truncated) instead of being captured.
  std::optional<std::filesystem::path> stdout_file = {};
  // RLIMIT_FSIZE in bytes for the command, with SIGXFSZ ignored, so that a write past it fails
  // with EFBIG as a full disk fails with ENOSPC.
  std::optional<std::size_t> file_size_limit = {};
  // RLIMIT_AS in bytes for the command: allocations past it fail (std::bad_alloc), as they do on
  // a machine without overcommit.
  std::optional<std::size_t> address_space_limit = {};
  std::filesystem::path working_directory = {};  // empty: the test's own
  // "NAME=value" entries that replace (or add to) the test's environment for the command.
  std::vector<std::string> environment = {};
  // A folder whose new entries the run reports (CliRun::new_files).
  std::optional<std::filesystem::path> watch_folder = {};
  // The command is killed (SIGALRM) after this long, so that a test fails rather than hangs.
  unsigned timeout_seconds = 300;
};

struct CliRun {
  int exit_code = -1;  // -1: killed by a signal (see signal)
  int signal = 0;
  std::string out, err;
  long peak_rss_kb = 0;                // the command's peak resident memory
  std::vector<std::string> new_files;  // entries of options.watch_folder it made, sorted

  std::string all() const { return out + err; }
};

// Runs skinray with `arguments` (each one argument, no shell).
CliRun run_skinray(const std::vector<std::string>& arguments, const CliOptions& options = {});
// The same with the arguments split at spaces ('...' quotes a word; no other shell syntax).
CliRun run_skinray(const std::string& arguments, const CliOptions& options = {});

// The names of the entries of `folder` (hidden ones too), sorted.
std::vector<std::string> files_in(const std::filesystem::path& folder);

// A new empty folder under the build tree for one test.
std::filesystem::path fresh_folder(const std::string& name);
// fresh_folder named after the running test ("Suite.Name"): tests run in parallel.
std::filesystem::path fresh_test_folder();

std::string read_file(const std::filesystem::path& path);

}  // namespace skinray::test
