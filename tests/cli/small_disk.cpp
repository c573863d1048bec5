#include "tests/cli/small_disk.h"

#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace skinray::test {

namespace fs = std::filesystem;

SmallDisk::SmallDisk(std::size_t bytes)
    : path_(fresh_folder("small_disk_" + std::to_string(::getpid()))) {
  const std::string options = "size=" + std::to_string(bytes) + ",mode=0755";
  mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) == 0;
}

SmallDisk::~SmallDisk() {
  if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::size_t SmallDisk::free_bytes() const {
  struct statvfs info {};
  if (::statvfs(path_.c_str(), &info) != 0) return 0;
  return std::size_t(info.f_bavail) * info.f_frsize;
}

void SmallDisk::leave_free(std::size_t free_bytes) {
  make_room();
  const std::size_t available = this->free_bytes();
  if (available <= free_bytes) return;
  // tmpfs allocates whole pages: round the filler up to pages.
  const std::size_t page = std::size_t(::sysconf(_SC_PAGE_SIZE));
  const std::size_t filler = (available - free_bytes + page - 1) / page * page;
  std::ofstream out(path_ / ".filler", std::ios::binary);
  const std::vector<char> chunk(1 << 16, 'f');
  for (std::size_t done = 0; done < filler && out;) {
    const std::size_t n = std::min(chunk.size(), filler - done);
    out.write(chunk.data(), std::streamsize(n));
    done += n;
  }
}

void SmallDisk::make_room() {
  std::error_code ec;
  fs::remove(path_ / ".filler", ec);
}

}  // namespace skinray::test
