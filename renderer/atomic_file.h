// Output files that appear whole or not at all: write to a temporary name in the same folder,
// then rename over the final name (atomic on POSIX file systems).
#pragma once

#include <filesystem>

namespace skinray {

class AtomicOutput {
 public:
  // Throws InputError when the folder of `final_path` does not exist or is not writable.
  explicit AtomicOutput(std::filesystem::path final_path);
  ~AtomicOutput();  // removes the temporary file unless commit() succeeded
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // Where to write: same folder and extension as the final path (so that writers that pick a
  // format by extension, such as OpenImageIO, still do), hidden, with a unique part.
  const std::filesystem::path& temp_path() const { return temp_path_; }
  const std::filesystem::path& final_path() const { return final_path_; }
  // Renames the temporary file to the final name. Throws InputError on failure.
  void commit();

 private:
  std::filesystem::path final_path_, temp_path_;
  bool committed_ = false;
};

}  // namespace skinray
