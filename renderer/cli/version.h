// skinray --version: what the build is (version, git commit) and what it runs with (Embree,
// OpenImageIO, the skinning and Embree kernels this CPU takes).
#pragma once

#include <string>

namespace skinray::cli {

std::string version_text();

// Its first line: "skinray 0.1.0 (git 1a2b3c4)".
std::string version_line();

}  // namespace skinray::cli
