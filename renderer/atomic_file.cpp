#include "renderer/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

#include "skinning/character.h"

namespace skinray {

namespace fs = std::filesystem;

AtomicOutput::AtomicOutput(fs::path final_path) : final_path_(std::move(final_path)) {
  const fs::path folder = final_path_.has_parent_path() ? final_path_.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw InputError(final_path_.string() + ": cannot write: folder '" + folder.string() +
                     "' does not exist");
  if (::access(folder.c_str(), W_OK) != 0)
    throw InputError(final_path_.string() + ": cannot write: folder '" + folder.string() +
                     "' is not writable");
  static std::atomic<unsigned> counter{0};
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "." + string.
  std::string name(1, '.');
  name += final_path_.stem().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(counter++);
  name += final_path_.extension().string();
  temp_path_ = folder / name;
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  fs::rename(temp_path_, final_path_, ec);
  if (ec) throw InputError(final_path_.string() + ": cannot write: " + ec.message());
  committed_ = true;
}

}  // namespace skinray
