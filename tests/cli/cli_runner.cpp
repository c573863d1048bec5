#include "tests/cli/cli_runner.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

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

fs::path fresh_test_folder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return fresh_folder(std::string(info->test_suite_name()) + "." + info->name());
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

  // Output is captured through pipes, which RLIMIT_FSIZE does not limit (files would be).
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error("run_skinray: pipe failed");
  const std::vector<std::string> before =
      options.watch_folder ? files_in(*options.watch_folder) : std::vector<std::string>{};
  const std::string stdout_file = options.stdout_file ? options.stdout_file->string() : "";
  const pid_t child = ::fork();
  if (child < 0) throw std::runtime_error("run_skinray: fork failed");
  if (child == 0) {
    const int out = stdout_file.empty()
                        ? out_pipe[1]
                        : ::open(stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = ::open("/dev/null", O_RDONLY);
    if (out < 0 || in < 0) ::_exit(127);
    ::dup2(in, 0), ::dup2(out, 1), ::dup2(err_pipe[1], 2);  // dup2 clears close-on-exec
    if (!options.working_directory.empty() && ::chdir(options.working_directory.c_str()) != 0)
      ::_exit(127);
    if (options.file_size_limit) {
      ::signal(SIGXFSZ, SIG_IGN);  // ignored dispositions survive exec
      const rlimit limit{rlim_t(*options.file_size_limit), rlim_t(*options.file_size_limit)};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    if (options.address_space_limit) {
      const rlimit limit{rlim_t(*options.address_space_limit),
                         rlim_t(*options.address_space_limit)};
      ::setrlimit(RLIMIT_AS, &limit);
    }
    ::alarm(options.timeout_seconds);  // pending alarms survive exec
    ::execve(binary.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]), ::close(err_pipe[1]);
  CliRun run;
  // Both pipes are drained together, so that neither fills up and blocks the command.
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&run.out, &run.err};
  for (int open_pipes = 2; open_pipes > 0;) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buffer[4096];
      const ssize_t n = ::read(fds[k].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[k]->append(buffer, std::size_t(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open_pipes;
      }
    }
  }
  int status = -1;
  rusage usage{};
  pid_t waited = -1;
  while ((waited = ::wait4(child, &status, 0, &usage)) < 0 && errno == EINTR) {
  }
  if (waited != child) throw std::runtime_error("run_skinray: wait4 failed");
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  run.peak_rss_kb = usage.ru_maxrss;
  if (options.watch_folder)
    for (const std::string& name : files_in(*options.watch_folder))
      if (!std::binary_search(before.begin(), before.end(), name)) run.new_files.push_back(name);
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
