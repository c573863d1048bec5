// A small file system that is (nearly) full, for tests of what a command does when a write
// fails: a tmpfs mounted for the test where that is permitted (root, as in CI), unmounted again
// even when the test fails. Where mounting is not permitted, tests fall back to RLIMIT_FSIZE
// (CliOptions::file_size_limit), which makes a write fail past a size as a full disk does.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>

namespace skinray::test {

class SmallDisk {
 public:
  // Mounts a tmpfs of `bytes` at a fresh folder; mounted() tells whether that worked.
  explicit SmallDisk(std::size_t bytes);
  ~SmallDisk();
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;

  bool mounted() const { return mounted_; }
  const std::filesystem::path& path() const { return path_; }
  // Fills the disk with a file (`.filler`) so that about `free_bytes` remain.
  void leave_free(std::size_t free_bytes);
  // Removes the filler: the disk is empty again.
  void make_room();
  std::size_t free_bytes() const;

 private:
  std::filesystem::path path_;
  bool mounted_ = false;
};

}  // namespace skinray::test
