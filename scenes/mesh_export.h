// Posed meshes as files other tools open (Blender, MeshLab): binary little-endian PLY with one
// vertex and one face list for the whole scene, or OBJ with one `o` group per primitive.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "skinning/posing.h"

namespace skinray {

enum class MeshFormat { kPly, kObj };

// By the file extension (.ply, .obj; any case); nullopt for anything else.
std::optional<MeshFormat> mesh_format_for(const std::filesystem::path& path);

// One primitive to write: world-space positions and unit normals (same length), triangles
// indexing them.
struct MeshExportPart {
  std::string name;
  const Vec3Soa* positions = nullptr;
  const Vec3Soa* normals = nullptr;
  std::span<const glm::uvec3> triangles;
};

// The parts of a posed character with the normals of `method` (which must have been posed).
std::vector<MeshExportPart> posed_mesh_parts(const Character& character,
                                             const PosedCharacter& posed, NormalMethod method);

// PLY: `x y z nx ny nz` floats per vertex, faces as uchar count + uint indices, parts
// concatenated in order (indices offset accordingly). `comment` goes into the header.
void write_ply(std::ostream& out, std::span<const MeshExportPart> parts,
               const std::string& comment = "");
// OBJ: per part `o name`, its `v` and `vn` lines, faces `f a//a b//b c//c` (1-based, global).
void write_obj(std::ostream& out, std::span<const MeshExportPart> parts,
               const std::string& comment = "");

// Writes `parts` to `path` in the format its extension names, whole or not at all
// (AtomicOutput). Throws InputError for an unknown extension or a folder that cannot be written.
void write_mesh_file(const std::filesystem::path& path, std::span<const MeshExportPart> parts,
                     const std::string& comment = "");

}  // namespace skinray
