#include "renderer/images/image_library.h"

#include <dlfcn.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

namespace skinray {

namespace fs = std::filesystem;

namespace {

constexpr const char* kModuleFile = "libskinray_images.so";
constexpr const char* kFactory = "skinray_image_library";
constexpr const char* kVersion = "skinray_image_library_version";

// Next to the running executable (the skinray command's folder, where the build puts the
// module), or in ../lib/skinray from it (where cmake --install and the .deb put it), else where
// this build put it (for tests and benchmarks in other folders).
fs::path module_path() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error)
    for (const fs::path& folder :
         {exe.parent_path(), exe.parent_path().parent_path() / "lib" / "skinray"})
      if (fs::exists(folder / kModuleFile, error)) return folder / kModuleFile;
  return SKINRAY_IMAGE_MODULE;
}

ImageLibrary* load_module() {
  const fs::path path = module_path();
  // Never closed: the interface lives until exit, and OpenImageIO's libraries do not all
  // support unloading.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle)
    throw std::runtime_error("cannot load the image module " + path.string() + ": " + dlerror());
  using Version = int (*)();
  const auto version = reinterpret_cast<Version>(dlsym(handle, kVersion));
  if (!version || version() != kImageLibraryVersion)
    throw std::runtime_error("the image module " + path.string() +
                             " is from another version of skinray: rebuild it");
  using Factory = ImageLibrary* (*)();
  const auto factory = reinterpret_cast<Factory>(dlsym(handle, kFactory));
  if (!factory)
    throw std::runtime_error("the image module " + path.string() + " has no " + kFactory);
  return factory();
}

// TBB's thread limit while the module loads: one thread fewer than it has. The load is a single
// thread of work that every image waits for (0.3 s of CPU, mostly the dynamic loader); with
// every core busy besides, it took a third longer, and a comparison still on 2 cores took
// 0.56 s instead of 0.50.
std::unique_ptr<tbb::global_control> leave_a_core_for_the_load() {
  const std::size_t threads =
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  if (threads < 2) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               threads - 1);
}

// The process's one loading of the module, started by the first caller; `leave_a_core` (the
// first caller's) holds TBB to one thread fewer until the load ends. A function-local static
// because a loaded shared library is process-wide state anyway; its destructor at exit waits
// for a load in progress.
std::shared_future<ImageLibrary*>& loading(bool leave_a_core = false) {
  static std::shared_future<ImageLibrary*> future =
      std::async(std::launch::async, [control = leave_a_core ? leave_a_core_for_the_load()
                                                             : nullptr]() mutable {
        const std::unique_ptr<tbb::global_control> released_on_return = std::move(control);
        return load_module();
      }).share();
  return future;
}

}  // namespace

void preload_image_library() {
  std::error_code error;
  if (const fs::path path = module_path(); !fs::exists(path, error))
    throw std::runtime_error("cannot find the image module " + path.string() +
                             " (it belongs next to the skinray executable)");
  // TBB opens optional libraries of its own with dlopen the first time it runs tasks; started
  // while the module loads, it would wait on the dynamic loader's lock for the whole load. So
  // its worker threads start first.
  tbb::parallel_for(0, 2, [](int) {});
  (void)loading(/*leave_a_core=*/true);
}

bool image_library_loaded() {
  return loading().wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

ImageLibrary& image_library() {
  return *loading().get();
}

}  // namespace skinray
