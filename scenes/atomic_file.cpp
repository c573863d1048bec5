#include "scenes/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>  // renameat2
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <random>
#include <set>
#include <system_error>
#include <vector>

#include "skinning/base/input_error.h"

namespace skinray {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTempMarker = ".tmp@";

fs::path folder_of(const fs::path& path) {
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

// Flushes what was written to `path` (a file or a folder) to the disk.
int sync_path(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return errno;
  const int error = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return error;
}

// Throws InputError unless the folder `path` goes into exists and is writable.
void check_parent_folder(const fs::path& path) {
  const fs::path folder = folder_of(path);
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw InputError(path.string() + ": cannot write: folder '" + folder.string() +
                     "' does not exist");
  if (::access(folder.c_str(), W_OK) != 0)
    throw InputError(path.string() + ": cannot write: folder '" + folder.string() +
                     "' is not writable");
}

// ".NAME.tmp@HOST@PID@R.EXT" beside `final_path` (NAME: the stem shortened so that the name stays
// within NAME_MAX where the final one does; R: 64 random bits, so that nobody can plant a link
// at a name before it is made; EXT kept so that writers that go by the extension still work).
fs::path temp_sibling(const fs::path& final_path, const std::string& name, const std::string& ext) {
  std::random_device random;
  char bits[24];
  std::snprintf(bits, sizeof bits, "%08x%08x", unsigned(random()), unsigned(random()));
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "." + string.
  std::string temp(1, '.');
  temp += name.substr(0, 96);
  temp += kTempMarker;
  temp += this_host_name();
  temp += '@';
  temp += std::to_string(::getpid());
  temp += '@';
  temp += bits;
  temp += ext;
  return folder_of(final_path) / temp;
}

// This process's temporary files and folders not committed yet, so that a signal does not leave
// them behind (remove_own_temporaries), and the folders whose stale temporaries it has removed.
// Process-wide by nature, as signals are.
class TempRegistry {
 public:
  static TempRegistry& get() {
    // Never destroyed: the signal thread may use it while the process exits.
    static TempRegistry& registry = *new TempRegistry;
    return registry;
  }
  // Before the path is made, so that no signal finds it made but unknown.
  void add(const fs::path& path) {
    const std::lock_guard lock(mutex_);
    paths_.push_back(path);
  }
  void remove(const fs::path& path) {
    const std::lock_guard lock(mutex_);
    std::erase(paths_, path);
  }
  void add_writer(pid_t pid) {
    const std::lock_guard lock(mutex_);
    writers_.push_back(pid);
  }
  void remove_writer(pid_t pid) {
    const std::lock_guard lock(mutex_);
    std::erase(writers_, pid);
  }
  // Ends the writing processes, removes every path, and keeps the lock for good: whatever
  // thread would make another temporary waits until the process ends.
  void remove_all_for_good() {
    mutex_.lock();
    for (pid_t pid : writers_) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
    for (const fs::path& path : paths_) {
      std::error_code ec;
      // A folder another thread was writing into may have gained a file meanwhile: again.
      for (int attempt = 0;
           attempt < 3 && fs::remove_all(path, ec) == static_cast<std::uintmax_t>(-1); ++attempt) {
      }
    }
    paths_.clear();
  }
  // True the first time a folder is named (canonical): its stale temporaries are due.
  bool first_visit(const fs::path& folder) {
    std::error_code ec;
    const fs::path key = fs::weakly_canonical(folder, ec);
    const std::lock_guard lock(mutex_);
    return visited_.insert(key.string()).second;
  }

 private:
  std::mutex mutex_;
  std::vector<fs::path> paths_;
  std::vector<pid_t> writers_;
  std::set<std::string> visited_;
};

// Once per folder and process, before the first temporary goes there: the stale temporaries of
// killed runs on this host are removed (remove_leftover_temps).
void clean_folder_once(const fs::path& folder) {
  if (!TempRegistry::get().first_visit(folder)) return;
  try {
    remove_leftover_temps(folder);
  } catch (const InputError&) {
    // A folder that cannot be listed is reported by the write that follows, if it matters.
  }
}

}  // namespace

std::string write_error(const fs::path& path, int error) {
  return path.string() + ": cannot write: " + std::strerror(error);
}

std::string this_host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "localhost";
  std::string host(name);
  for (char& c : host)  // a host name never has these, but the name must stay parseable
    if (c == '@' || c == '/') c = '_';
  return host;
}

void remove_own_temporaries() {
  TempRegistry::get().remove_all_for_good();
}

AtomicOutput::AtomicOutput(fs::path final_path) : final_path_(std::move(final_path)) {
  check_parent_folder(final_path_);
  std::error_code ec;
  if (fs::is_directory(final_path_, ec))
    throw InputError(final_path_.string() + ": cannot write: it is a folder");
  clean_folder_once(folder_of(final_path_));
  temp_path_ = next_temp_path();
}

fs::path AtomicOutput::next_temp_path() const {
  return temp_sibling(final_path_, final_path_.stem().string(), final_path_.extension().string());
}

void AtomicOutput::set_writer_process(pid_t pid) {
  if (writer_pid_ > 0) TempRegistry::get().remove_writer(writer_pid_);
  writer_pid_ = pid;
  if (pid > 0) TempRegistry::get().add_writer(pid);
}

AtomicOutput::~AtomicOutput() {
  if (writer_pid_ > 0) TempRegistry::get().remove_writer(writer_pid_);
  // Only what this object made: never a file that was there before.
  std::error_code ec;
  if (!committed_ && created_) fs::remove(temp_path_, ec);
  if (!private_folder_.empty()) fs::remove_all(private_folder_, ec);
  TempRegistry::get().remove(temp_path_);
  TempRegistry::get().remove(private_folder_);
}

const fs::path& AtomicOutput::writer_path() {
  if (private_folder_.empty()) {
    // mkdtemp: a new folder of mode 0700 under a random name, so that nobody else can have put
    // a link where the writer will write.
    std::string pattern = temp_sibling(final_path_, final_path_.stem().string(), "").string();
    pattern.resize(pattern.rfind('@') + 1);
    pattern += "XXXXXX";
    if (!::mkdtemp(pattern.data())) throw InputError(write_error(final_path_, errno));
    private_folder_ = pattern;
    TempRegistry::get().add(private_folder_);
    temp_path_ = private_folder_ / final_path_.filename();
  }
  return temp_path_;
}

void AtomicOutput::write(std::span<const unsigned char> bytes) {
  // O_EXCL | O_NOFOLLOW: a file or link already under the temporary name (planted in a shared
  // folder) is never written through; the next name is tried instead.
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    if (attempt > 0) temp_path_ = next_temp_path();
    TempRegistry::get().add(temp_path_);
    fd = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) {
      const int error = errno;
      TempRegistry::get().remove(temp_path_);  // not ours
      errno = error;
      if (error != EEXIST) break;
    }
  }
  if (fd < 0) throw InputError(write_error(final_path_, errno));
  created_ = true;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // write() returns 0 only for a zero-length request; treat it as "no space" to end the loop.
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw InputError(write_error(final_path_, error));
    }
    done += static_cast<std::size_t>(n);
  }
  // Flushed through the descriptor that wrote; close() can report a delayed write error (NFS).
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    throw InputError(write_error(final_path_, error));
  }
  if (::close(fd) != 0) throw InputError(write_error(final_path_, errno));
  synced_ = true;
}

void AtomicOutput::commit() {
  // Without the flush, a crash after the rename could leave a complete name with lost data.
  // (write() flushed already; a file another writer made is flushed here.)
  if (!synced_)
    if (const int error = sync_path(temp_path_, O_RDONLY))
      throw InputError(write_error(final_path_, error));
  // rename() replaces a link under the final name; it never writes through one.
  std::error_code ec;
  fs::rename(temp_path_, final_path_, ec);
  if (ec) throw InputError(final_path_.string() + ": cannot write: " + ec.message());
  committed_ = true;
  TempRegistry::get().remove(temp_path_);
  sync_path(folder_of(final_path_), O_RDONLY | O_DIRECTORY);  // the rename itself; best effort
}

bool AtomicOutput::commit_if_absent() {
  if (!synced_)
    if (const int error = sync_path(temp_path_, O_RDONLY))
      throw InputError(write_error(final_path_, error));
  // link() never replaces; where the file system has no hard links, renameat2(NOREPLACE).
  bool placed = ::link(temp_path_.c_str(), final_path_.c_str()) == 0;
  if (!placed && errno != EEXIST) {
    if (errno != EPERM && errno != EOPNOTSUPP && errno != ENOSYS)
      throw InputError(write_error(final_path_, errno));
    if (::renameat2(AT_FDCWD, temp_path_.c_str(), AT_FDCWD, final_path_.c_str(),
                    RENAME_NOREPLACE) != 0) {
      if (errno == EEXIST) return false;
      throw InputError(write_error(final_path_, errno));
    }
    placed = true;
  }
  if (!placed) return false;  // EEXIST: the destructor removes the temporary file
  std::error_code ec;
  fs::remove(temp_path_, ec);  // (after a rename there is nothing left to remove)
  TempRegistry::get().remove(temp_path_);
  committed_ = true;
  sync_path(folder_of(final_path_), O_RDONLY | O_DIRECTORY);  // best effort, as commit()
  return true;
}

void write_file_atomically(const fs::path& path, std::span<const unsigned char> bytes) {
  AtomicOutput output(path);
  output.write(bytes);
  output.commit();
}

AtomicFolder::AtomicFolder(fs::path final_path, bool replaceable)
    : final_path_(std::move(final_path)) {
  if (final_path_.filename().empty()) final_path_ = final_path_.parent_path();  // "dir/"
  // "." and ".." cannot be renamed (EBUSY) or exchanged: refused before any work.
  const std::string name = final_path_.filename().string();
  if (name == "." || name == ".." || final_path_.empty() || final_path_ == final_path_.root_path())
    throw InputError((final_path_.empty() ? std::string(".") : final_path_.string()) +
                     ": cannot write a folder over '.', '..' or '/': name the new folder, e.g. "
                     "-o report");
  check_parent_folder(final_path_);
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(final_path_, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status))
      throw InputError(final_path_.string() + ": cannot write: it exists and is not a folder");
    if (!replaceable && !fs::is_empty(final_path_, ec))
      throw InputError(final_path_.string() +
                       ": cannot write: the folder exists and holds other files; choose another "
                       "name or remove it");
  }
  clean_folder_once(folder_of(final_path_));
  temp_path_ = temp_sibling(final_path_, final_path_.filename().string(), "");
}

AtomicFolder::~AtomicFolder() {
  if (created_ && !committed_) {
    std::error_code ec;
    fs::remove_all(temp_path_, ec);
  }
  if (created_) TempRegistry::get().remove(temp_path_);
}

const fs::path& AtomicFolder::temp_path() {
  if (!created_) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      if (attempt > 0) temp_path_ = temp_sibling(final_path_, final_path_.filename().string(), "");
      TempRegistry::get().add(temp_path_);
      if (::mkdir(temp_path_.c_str(), 0777) == 0) {
        created_ = true;
        return temp_path_;
      }
      const int error = errno;
      TempRegistry::get().remove(temp_path_);  // not ours
      errno = error;
      if (error != EEXIST) break;
    }
    throw InputError(write_error(final_path_, errno));
  }
  return temp_path_;
}

void AtomicFolder::commit() {
  temp_path();  // an output with no files is still a (complete) folder
  if (const int error = sync_path(temp_path_, O_RDONLY | O_DIRECTORY))
    throw InputError(write_error(final_path_, error));
  // rename() replaces a missing or empty folder; a full one is exchanged, then removed.
  if (::rename(temp_path_.c_str(), final_path_.c_str()) != 0) {
    const int error = errno;
    if (error != ENOTEMPTY && error != EEXIST) throw InputError(write_error(final_path_, error));
    if (::renameat2(AT_FDCWD, temp_path_.c_str(), AT_FDCWD, final_path_.c_str(), RENAME_EXCHANGE) !=
        0)
      throw InputError(write_error(final_path_, errno));
    std::error_code ec;
    fs::remove_all(temp_path_, ec);  // now the old folder
  }
  committed_ = true;
  sync_path(folder_of(final_path_), O_RDONLY | O_DIRECTORY);  // the rename itself; best effort
}

std::optional<TempFileOwner> parse_temp_name(const std::string& file_name) {
  if (file_name.empty() || file_name[0] != '.') return std::nullopt;
  const std::size_t marker = file_name.find(kTempMarker);
  if (marker == std::string::npos) return std::nullopt;
  const std::size_t host_start = marker + std::strlen(kTempMarker);
  const std::size_t host_end = file_name.find('@', host_start);
  if (host_end == std::string::npos || host_end == host_start) return std::nullopt;
  const std::size_t pid_end = file_name.find('@', host_end + 1);
  if (pid_end == std::string::npos || pid_end == host_end + 1) return std::nullopt;
  TempFileOwner owner;
  owner.host = file_name.substr(host_start, host_end - host_start);
  long pid = 0;
  for (std::size_t i = host_end + 1; i < pid_end; ++i) {
    if (file_name[i] < '0' || file_name[i] > '9' || pid > 100000000) return std::nullopt;
    pid = pid * 10 + (file_name[i] - '0');
  }
  if (pid <= 0) return std::nullopt;
  owner.pid = static_cast<pid_t>(pid);
  return owner;
}

LeftoverTemps remove_leftover_temps(const fs::path& folder) {
  TempRegistry::get().first_visit(folder);  // so that no AtomicOutput there scans it again
  LeftoverTemps result;
  const std::string host = this_host_name();
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) throw InputError(folder.string() + ": cannot list the folder: " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) throw InputError(folder.string() + ": cannot list the folder: " + ec.message());
    const fs::directory_entry& entry = *it;
    const std::optional<TempFileOwner> owner = parse_temp_name(entry.path().filename().string());
    // Files, and folders (AtomicFolder's, a writer's private one), that are not links and are
    // this user's: never another user's folder, or one planted under such a name.
    struct stat st {};
    if (!owner || ::lstat(entry.path().c_str(), &st) != 0 ||
        !(S_ISREG(st.st_mode) || S_ISDIR(st.st_mode)) || st.st_uid != ::geteuid())
      continue;
    // kill(pid, 0) fails with ESRCH only when no such process exists (EPERM: it runs).
    const bool gone = owner->host == host && owner->pid != ::getpid() &&
                      ::kill(owner->pid, 0) != 0 && errno == ESRCH;
    std::error_code remove_error;
    if (gone && fs::remove_all(entry.path(), remove_error) > 0 && !remove_error)
      result.removed.push_back(entry.path());
    else
      result.ignored.push_back(entry.path());
  }
  return result;
}

}  // namespace skinray
