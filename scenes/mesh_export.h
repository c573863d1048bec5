// Posed meshes as files other tools open (Blender, MeshLab): binary little-endian PLY with one
// vertex and one face list for the whole scene, or OBJ with one `o` group per primitive.
#pragma once

#include <array>
#include <cstdint>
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

// A vertex colour as PLY's `red green blue` uchar properties hold it (sRGB codes).
using VertexColour = std::array<uint8_t, 3>;

// One primitive to write: positions (relative to `origin`) and unit normals (same length),
// triangles indexing them, and optionally tangents (xyz, w = +-1 handedness; empty: none) and
// vertex colours (empty: none; PLY only).
struct MeshExportPart {
  std::string name;
  const Vec3Soa* positions = nullptr;
  const Vec3Soa* normals = nullptr;
  std::span<const glm::uvec3> triangles;
  std::span<const glm::vec4> tangents;
  std::span<const VertexColour> colours = {};
  glm::dvec3 origin{0.0};  // the files hold origin + position, in world space
};

// The parts of a posed character with the normals of `method` (which must have been posed).
std::vector<MeshExportPart> posed_mesh_parts(const Character& character,
                                             const PosedCharacter& posed, NormalMethod method);

// The bind pose: each primitive's prepared rest vertices as the file holds them (mesh space: no
// node transform, no skinning), its rest normals and its tangents (from the file or
// generated). Owns the arrays that `parts` points into, so it is neither copied nor moved.
struct RestMeshExport {
  explicit RestMeshExport(const PreparedCharacter& prepared);
  RestMeshExport(const RestMeshExport&) = delete;
  RestMeshExport& operator=(const RestMeshExport&) = delete;

  std::vector<MeshExportPart> parts;

 private:
  std::vector<Vec3Soa> positions_, normals_;
  std::vector<std::vector<glm::vec4>> tangents_;
};

// PLY: `x y z nx ny nz` floats per vertex (with `tangents`, also `tx ty tz tw`: 0 0 0 0 where a
// part has none; when the parts have colours, every part must, then `red green blue` uchars),
// faces as uchar count + uint indices, parts concatenated in order (indices offset
// accordingly). `comment` goes into the header, one line each at its line breaks.
void write_ply(std::ostream& out, std::span<const MeshExportPart> parts,
               const std::string& comment = "", bool tangents = false);
// OBJ: per part `o name`, its `v` and `vn` lines, faces `f a//a b//b c//c` (1-based, global).
void write_obj(std::ostream& out, std::span<const MeshExportPart> parts,
               const std::string& comment = "");

// Writes `parts` to `path` in the format its extension names, whole or not at all
// (AtomicOutput). Throws InputError for an unknown extension, tangents or colours asked of OBJ
// (it has no such attribute) or a folder that cannot be written.
void write_mesh_file(const std::filesystem::path& path, std::span<const MeshExportPart> parts,
                     const std::string& comment = "", bool tangents = false);

}  // namespace skinray
