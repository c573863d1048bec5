// The floor of every command that writes an image: a process that only loads the image module
// (OpenImageIO and its ~260 libraries, renderer/images/image_library.h) and exits.
// tests/bench/summary times it as a whole process beside `render` and `compare`.
#include <cstdio>
#include <exception>

#include "renderer/images/image_library.h"

int main() {
  try {
    (void)skinray::image_library();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "image_module_load: %s\n", e.what());
    return 1;
  }
  return 0;
}
