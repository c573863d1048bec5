#include "tests/cli/cli_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <iterator>
#include <sstream>

extern char** environ;

namespace skinray::test {

namespace fs = std::filesystem;

fs::path skinray_binary() {
  return fs::path(SKINRAY_CLI);
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::path(SKINRAY_BINARY_DIR) / "cli_test_output" / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

std::vector<std::string> files_in(const fs::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

CliRun run_skinray(const std::vector<std::string>& arguments, const CliOptions& options) {
  const fs::path capture =
      fs::temp_directory_path() / ("skinray_cli_" + std::to_string(::getpid()));
  fs::create_directories(capture);
  const fs::path out_path = options.stdout_file.value_or(capture / "out");
  const fs::path err_path = capture / "err";
  const std::string binary = skinray_binary().string();
  std::vector<char*> argv = {const_cast<char*>(binary.c_str())};
  for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  // The environment is made before fork: only async-signal-safe calls between fork and exec.
  std::vector<std::string> environment = options.environment;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    const bool replaced = std::any_of(
        environment.begin(), environment.end(),
        [&](const std::string& x) { return x.compare(0, name.size() + 1, name + "=") == 0; });
    if (!replaced) environment.push_back(entry);
  }
  std::vector<char*> envp;
  for (std::string& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);

  const std::vector<std::string> before =
      options.watch_folder ? files_in(*options.watch_folder) : std::vector<std::string>{};
  const pid_t child = ::fork();
  if (child == 0) {
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = ::open("/dev/null", O_RDONLY);
    if (out < 0 || err < 0 || in < 0) ::_exit(127);
    ::dup2(in, 0), ::dup2(out, 1), ::dup2(err, 2);
    if (!options.working_directory.empty() && ::chdir(options.working_directory.c_str()) != 0)
      ::_exit(127);
    if (options.file_size_limit) {
      ::signal(SIGXFSZ, SIG_IGN);  // ignored dispositions survive exec
      const rlimit limit{rlim_t(*options.file_size_limit), rlim_t(*options.file_size_limit)};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    ::alarm(options.timeout_seconds);  // pending alarms survive exec
    ::execve(binary.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  CliRun run;
  int status = 0;
  rusage usage{};
  while (::wait4(child, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  run.peak_rss_kb = usage.ru_maxrss;
  if (!options.stdout_file) run.out = read_file(out_path);
  run.err = read_file(err_path);
  if (options.watch_folder)
    for (const std::string& name : files_in(*options.watch_folder))
      if (!std::binary_search(before.begin(), before.end(), name)) run.new_files.push_back(name);
  fs::remove_all(capture);
  return run;
}

CliRun run_skinray(const std::string& arguments, const CliOptions& options) {
  // Words split at spaces; '...' quotes a word with spaces (as tests quote paths).
  std::vector<std::string> words;
  std::string word;
  bool in_word = false, quoted = false;
  for (char c : arguments) {
    if (c == '\'') {
      quoted = !quoted, in_word = true;
    } else if (c == ' ' && !quoted) {
      if (in_word) words.push_back(word);
      word.clear(), in_word = false;
    } else {
      word += c, in_word = true;
    }
  }
  if (in_word) words.push_back(word);
  return run_skinray(words, options);
}

}  // namespace skinray::test
