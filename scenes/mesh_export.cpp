#include "scenes/mesh_export.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "scenes/atomic_file.h"

namespace skinray {

std::optional<MeshFormat> mesh_format_for(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".ply") return MeshFormat::kPly;
  if (extension == ".obj") return MeshFormat::kObj;
  return std::nullopt;
}

std::vector<MeshExportPart> posed_mesh_parts(const Character& character,
                                             const PosedCharacter& posed, NormalMethod method) {
  if (posed.parts.size() != character.parts.size())
    throw std::logic_error("posed_mesh_parts: posed character does not match the character");
  std::vector<MeshExportPart> parts;
  for (std::size_t i = 0; i < posed.parts.size(); ++i) {
    const PosedPart& part = posed.parts[i];
    const Vec3Soa& normals = part.normals[method_index(method)];
    if (normals.size() != part.positions.size())
      throw std::logic_error("posed_mesh_parts: method '" + std::string(method_name(method)) +
                             "' was not posed");
    parts.push_back({character.parts[i].name,
                     &part.positions,
                     &normals,
                     character.parts[i].mesh.triangles,
                     {},
                     {},
                     posed.origin});
  }
  return parts;
}

RestMeshExport::RestMeshExport(const PreparedCharacter& prepared) {
  const std::size_t count = prepared.parts.size();
  positions_.resize(count), normals_.resize(count), tangents_.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const PreparedMesh& mesh = prepared.parts[i];
    const RestMesh& rest = prepared.character->parts[i].mesh;
    positions_[i] = {mesh.x, mesh.y, mesh.z};
    normals_[i] = {mesh.nx, mesh.ny, mesh.nz};
    if (!rest.tangents.empty()) {
      // Flat parts may have copies of input vertices appended: each takes its source's tangent.
      tangents_[i].resize(mesh.vertex_count);
      for (std::size_t v = 0; v < mesh.vertex_count; ++v)
        tangents_[i][v] = rest.tangents[mesh.source_vertex.empty() ? v : mesh.source_vertex[v]];
    }
  }
  for (std::size_t i = 0; i < count; ++i)
    parts.push_back({prepared.character->parts[i].name, &positions_[i], &normals_[i],
                     prepared.parts[i].triangles, tangents_[i]});
}

namespace {

// What the files hold: the world position, rounded to float once.
glm::vec3 world_position(const MeshExportPart& part, std::size_t v) {
  return glm::vec3(glm::dvec3((*part.positions)[v]) + part.origin);
}

std::string one_line(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

void check_part(const MeshExportPart& part, bool colours) {
  if (!part.positions || !part.normals || part.positions->size() != part.normals->size() ||
      (!part.tangents.empty() && part.tangents.size() != part.positions->size()) ||
      (colours && part.colours.size() != part.positions->size()))
    throw std::logic_error("mesh export: part '" + part.name + "' has mismatched arrays");
}

bool has_colours(std::span<const MeshExportPart> parts) {
  return std::any_of(parts.begin(), parts.end(),
                     [](const MeshExportPart& part) { return !part.colours.empty(); });
}

// Little-endian regardless of the host.
void put_u32(std::string& out, uint32_t v) {
  const char bytes[4] = {char(v & 0xff), char(v >> 8 & 0xff), char(v >> 16 & 0xff),
                         char(v >> 24 & 0xff)};
  out.append(bytes, 4);
}
void put_f32(std::string& out, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(out, bits);
}

}  // namespace

void write_ply(std::ostream& out, std::span<const MeshExportPart> parts, const std::string& comment,
               bool tangents) {
  std::size_t vertices = 0, faces = 0;
  const bool colours = has_colours(parts);
  for (const MeshExportPart& part : parts) {
    check_part(part, colours);
    vertices += part.positions->size();
    faces += part.triangles.size();
  }
  out << "ply\nformat binary_little_endian 1.0\n";
  std::istringstream comment_lines(comment);
  for (std::string line; std::getline(comment_lines, line);)
    out << "comment " << one_line(line) << "\n";
  if (tangents)
    out << "comment tx ty tz tw: the tangent and its handedness (glTF TANGENT: bitangent = tw "
           "(n x t)); 0 0 0 0 where the primitive has none\n";
  out << "element vertex " << vertices << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n";
  if (tangents)
    out << "property float tx\nproperty float ty\nproperty float tz\nproperty float tw\n";
  if (colours) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << faces << "\n"
      << "property list uchar uint vertex_indices\nend_header\n";
  std::string block;
  for (const MeshExportPart& part : parts) {
    const Vec3Soa& p = *part.positions;
    const Vec3Soa& n = *part.normals;
    block.clear();
    block.reserve(p.size() * ((tangents ? 40 : 24) + (colours ? 3 : 0)));
    for (std::size_t v = 0; v < p.size(); ++v) {
      const glm::vec3 position = world_position(part, v);
      put_f32(block, position.x), put_f32(block, position.y), put_f32(block, position.z);
      put_f32(block, n.x[v]), put_f32(block, n.y[v]), put_f32(block, n.z[v]);
      if (tangents) {
        const glm::vec4 t = part.tangents.empty() ? glm::vec4(0.0f) : part.tangents[v];
        put_f32(block, t.x), put_f32(block, t.y), put_f32(block, t.z), put_f32(block, t.w);
      }
      if (colours) block.append(reinterpret_cast<const char*>(part.colours[v].data()), 3);
    }
    out.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
  uint32_t offset = 0;
  for (const MeshExportPart& part : parts) {
    block.clear();
    block.reserve(part.triangles.size() * 13);
    for (const glm::uvec3& t : part.triangles) {
      block.push_back(3);
      put_u32(block, offset + t.x), put_u32(block, offset + t.y), put_u32(block, offset + t.z);
    }
    out.write(block.data(), static_cast<std::streamsize>(block.size()));
    offset += static_cast<uint32_t>(part.positions->size());
  }
}

void write_obj(std::ostream& out, std::span<const MeshExportPart> parts,
               const std::string& comment) {
  if (!comment.empty()) out << "# " << one_line(comment) << "\n";
  char line[160];
  std::size_t offset = 1;  // OBJ indices are 1-based and global
  for (const MeshExportPart& part : parts) {
    check_part(part, false);
    std::string name = part.name.empty() ? "part" : part.name;
    std::replace_if(
        name.begin(), name.end(), [](unsigned char c) { return std::isspace(c); }, '_');
    out << "o " << name << "\n";
    const Vec3Soa& p = *part.positions;
    const Vec3Soa& n = *part.normals;
    for (std::size_t v = 0; v < p.size(); ++v) {
      const glm::vec3 position = world_position(part, v);
      std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", position.x, position.y, position.z);
      out << line;
    }
    for (std::size_t v = 0; v < n.size(); ++v) {
      std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", n.x[v], n.y[v], n.z[v]);
      out << line;
    }
    for (const glm::uvec3& t : part.triangles) {
      const std::size_t a = offset + t.x, b = offset + t.y, c = offset + t.z;
      std::snprintf(line, sizeof line, "f %zu//%zu %zu//%zu %zu//%zu\n", a, a, b, b, c, c);
      out << line;
    }
    offset += p.size();
  }
}

void write_mesh_file(const std::filesystem::path& path, std::span<const MeshExportPart> parts,
                     const std::string& comment, bool tangents) {
  const std::optional<MeshFormat> format = mesh_format_for(path);
  if (!format)
    throw InputError(path.string() + ": unknown mesh format '" + path.extension().string() +
                     "' (use .ply or .obj)");
  if (tangents && *format != MeshFormat::kPly)
    throw InputError(path.string() + ": OBJ has no tangent attribute (write .ply for tangents)");
  if (has_colours(parts) && *format != MeshFormat::kPly)
    throw InputError(path.string() + ": OBJ has no vertex colours (write .ply for colours)");
  AtomicOutput output(path);
  // Made in memory, then written by AtomicOutput, which checks every write and names the cause.
  std::ostringstream out(std::ios::binary);
  if (*format == MeshFormat::kPly)
    write_ply(out, parts, comment, tangents);
  else
    write_obj(out, parts, comment);
  const std::string bytes = std::move(out).str();
  output.write(bytes_of(bytes));
  output.commit();
}

}  // namespace skinray
