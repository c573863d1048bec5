// A textured quad for the golden of KHR_texture_transform: a checker on a square facing +Z,
// written at test time (glTF with its buffer and image beside it), once plain and once with
// its base colour texture moved by a known offset, rotation and scale.
#pragma once

#include <filesystem>

namespace skinray::golden {

// The transform of checker_transformed.gltf's base colour texture: the checker moved by
// kCheckerOffset, turned by kCheckerRotation radians and scaled by kCheckerScale.
inline constexpr float kCheckerOffset[2] = {0.25f, 0.125f};
inline constexpr float kCheckerRotation = 0.4f;
inline constexpr float kCheckerScale = 1.5f;

// Writes `folder`/checker_plain.gltf and `folder`/checker_transformed.gltf (and their
// checker.bin and checker.png). Throws std::runtime_error when a file cannot be written.
void write_checker_quads(const std::filesystem::path& folder);

}  // namespace skinray::golden
