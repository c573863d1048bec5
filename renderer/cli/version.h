// skinray --version: what the build is (version, git commit) and what it runs with (Embree,
// OpenImageIO, the skinning and Embree kernels this CPU takes).
#pragma once

#include <string>

namespace skinray::cli {

std::string version_text();

}  // namespace skinray::cli
