// Output files that appear whole or not at all: the bytes go to a temporary name in the same
// folder, every write is checked, the file is flushed to disk, and only then renamed over the
// final name (atomic on POSIX file systems). A file under its final name is therefore complete.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace skinray {

class AtomicOutput {
 public:
  // Throws InputError when the folder of `final_path` does not exist or is not writable, or
  // when `final_path` is a folder.
  explicit AtomicOutput(std::filesystem::path final_path);
  ~AtomicOutput();  // removes the temporary file unless commit() succeeded
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // Where write() writes: same folder and extension as the final path, hidden, named
  // ".STEM.tmp@HOST@PID@R.EXT" (R random) so that a later run can tell a leftover of a killed
  // process on this host (parse_temp_name) from a file another machine is still writing.
  const std::filesystem::path& temp_path() const { return temp_path_; }
  // For a writer of its own (ffmpeg) instead of write(): FINAL_NAME inside a private folder
  // that mkdtemp makes beside the final path (".STEM.tmp@HOST@PID@XXXXXX", mode 0700), so that
  // no link planted in a shared folder is written through; the folder is removed with the
  // object, and commit() renames the file out of it. Throws InputError.
  const std::filesystem::path& writer_path();
  // The process writing writer_path(): a signal that ends this one ends it first
  // (remove_own_temporaries), so that it neither writes on nor recreates the file.
  void set_writer_process(pid_t pid);
  const std::filesystem::path& final_path() const { return final_path_; }

  // Writes `bytes` as the whole temporary file, checking every write. Throws InputError naming
  // the final path and the cause (e.g. "No space left on device").
  void write(std::span<const unsigned char> bytes);
  // Flushes the temporary file to disk, renames it to the final name and flushes the folder.
  // Throws InputError on failure (the temporary file is then removed by the destructor).
  void commit();
  // The same, but only where nothing is under the final name yet (link(), which never replaces):
  // false, leaving what is there, when another process got there first.
  bool commit_if_absent();

 private:
  std::filesystem::path next_temp_path() const;

  std::filesystem::path final_path_, temp_path_;
  std::filesystem::path private_folder_;  // writer_path()'s; empty until asked for
  pid_t writer_pid_ = 0;
  bool committed_ = false;
  bool created_ = false;  // write() made the temporary file
  bool synced_ = false;   // and flushed it
};

// An output folder that appears whole or not at all: its files are written into a hidden
// temporary folder beside it (".NAME.tmp@HOST@PID@R", the same naming as AtomicOutput's), which
// commit() renames to the final name. A folder already under the final name is replaced only
// when the caller says it may be (an earlier output of the same kind, or empty): it is then
// exchanged with the new one in one step (renameat2 RENAME_EXCHANGE) and removed.
class AtomicFolder {
 public:
  // Throws InputError, creating nothing, when the parent folder does not exist or is not
  // writable, when the final path is a file, '.', '..' or '/', or when it is a folder that is
  // neither empty nor `replaceable`.
  AtomicFolder(std::filesystem::path final_path, bool replaceable);
  ~AtomicFolder();  // removes the temporary folder and its contents unless commit() succeeded
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  // The temporary folder to write into; created on the first call. Throws InputError.
  const std::filesystem::path& temp_path();
  const std::filesystem::path& final_path() const { return final_path_; }
  // Flushes the temporary folder, puts it under the final name (replacing the old folder, whose
  // contents are then removed) and flushes the parent. Throws InputError.
  void commit();

 private:
  std::filesystem::path final_path_, temp_path_;
  bool created_ = false, committed_ = false;
};

// The bytes of a string (JSON, SVG, XML, HTML, a PLY built in memory), for AtomicOutput::write
// and write_file_atomically.
inline std::span<const unsigned char> bytes_of(std::string_view text) {
  return {reinterpret_cast<const unsigned char*>(text.data()), text.size()};
}

// AtomicOutput(path).write(bytes), then commit().
void write_file_atomically(const std::filesystem::path& path, std::span<const unsigned char> bytes);

// "PATH: cannot write: " + strerror(error): the message of every failed output.
std::string write_error(const std::filesystem::path& path, int error);

// The owner recorded in a temporary file's name, if `file_name` is one (".STEM.tmp@HOST@PID@R").
struct TempFileOwner {
  std::string host;
  pid_t pid = 0;
};
std::optional<TempFileOwner> parse_temp_name(const std::string& file_name);

// Ends the writing processes (AtomicOutput::set_writer_process) and removes this process's
// temporary files and folders not committed yet (every AtomicOutput's and AtomicFolder's), then
// makes any later temporary wait for good: for a signal that ends the process (the command
// line's SIGINT, SIGTERM and SIGHUP handling), so that it leaves no debris.
void remove_own_temporaries();

// This machine's host name, as temporary names record it.
std::string this_host_name();

// Temporary files and folders in `folder` that runs left behind: those whose name records this
// host and a process that no longer runs are removed; the others (another host's, or a live
// process's) are listed and left alone, since shards on other machines may share the folder.
// AtomicOutput and AtomicFolder do this once per folder and process before their first write
// there (silently); a caller that wants the lists calls it first.
struct LeftoverTemps {
  std::vector<std::filesystem::path> removed, ignored;
};
LeftoverTemps remove_leftover_temps(const std::filesystem::path& folder);

}  // namespace skinray
