// A normal-mapped character made from a shared one, for the goldens of normal-map shading: the
// shared models have no normal map, and real ones (a Mixamo soldier, a dancer) cannot be
// committed or shared here. The model is written once per test run, never committed.
#pragma once

#include <filesystem>
#include <string>

namespace skinray::golden {

// Writes `folder`/`name`.glb: the binary glTF `source` with a normal map of bumps in texture
// space (`name`_normal.png beside it, 256 x 256, linear 8-bit RGB, a grid of domes) added to
// every material as its normalTexture (TEXCOORD_0, scale 1). The file has no TANGENT, so the
// loader generates MikkTSpace tangents. Throws std::runtime_error when `source` is not a
// binary glTF with a JSON and a BIN chunk or a file cannot be written.
void write_normal_mapped_model(const std::filesystem::path& source,
                               const std::filesystem::path& folder, const std::string& name);

}  // namespace skinray::golden
