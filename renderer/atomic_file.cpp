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
  temp_path_ = folder / ("." + final_path_.stem().string() + ".tmp" + std::to_string(::getpid()) +
                         "-" + std::to_string(counter++) + final_path_.extension().string());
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
  if (ec)
    throw InputError(final_path_.string() + ": cannot write: " + ec.message());
  committed_ = true;
}

}  // namespace skinray
