// PLY and OBJ export, read back byte by byte / line by line.
#include "scenes/mesh_export.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/scenes/gltf_test_file.h"

namespace skinray {
namespace {

Vec3Soa soa(const std::vector<glm::vec3>& points) {
  Vec3Soa out;
  for (const glm::vec3& p : points) {
    out.x.push_back(p.x);
    out.y.push_back(p.y);
    out.z.push_back(p.z);
  }
  return out;
}

struct TwoParts {
  Vec3Soa p0 = soa({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  Vec3Soa n0 = soa({{0, 0, 1}, {0, 0, 1}, {0, 0, -1}});
  std::vector<glm::uvec3> t0 = {{0, 1, 2}};
  Vec3Soa p1 = soa({{5, 5, 5}, {6, 5, 5}, {5, 6, 5}, {6, 6.5f, 5}});
  Vec3Soa n1 = soa({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.6f, 0.8f, 0}});
  std::vector<glm::uvec3> t1 = {{0, 1, 2}, {2, 1, 3}};
  std::vector<MeshExportPart> parts() const {
    return {{"arm skin", &p0, &n0, t0, {}}, {"hand", &p1, &n1, t1, {}}};
  }
};

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

template <typename T>
T read_le(const std::string& bytes, std::size_t& at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));  // the test host is little-endian
  at += sizeof(T);
  return value;
}

TEST(MeshExport, PlyIsOneBinaryVertexAndFaceListForTheWholeScene) {
  const TwoParts data;
  std::ostringstream out;
  write_ply(out, data.parts(), "test comment");
  const std::string bytes = out.str();
  const std::string header_end = "end_header\n";
  const std::size_t body = bytes.find(header_end) + header_end.size();
  const std::string header = bytes.substr(0, body);
  EXPECT_EQ(header,
            "ply\nformat binary_little_endian 1.0\ncomment test comment\n"
            "element vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
            "property float nx\nproperty float ny\nproperty float nz\nelement face 3\n"
            "property list uchar uint vertex_indices\nend_header\n");
  ASSERT_EQ(bytes.size(), body + 7 * 24 + 3 * 13);
  std::size_t at = body;
  std::vector<float> vertex6(6);
  for (int v = 0; v < 7; ++v)
    for (int c = 0; c < 6; ++c) {
      const float value = read_le<float>(bytes, at);
      if (v == 6) vertex6[c] = value;
      if (v == 1 && c == 0) {
        EXPECT_EQ(value, 1.0f);
      }
      if (v == 2 && c == 5) {
        EXPECT_EQ(value, -1.0f);
      }
    }
  EXPECT_EQ(vertex6, (std::vector<float>{6, 6.5f, 5, 0.6f, 0.8f, 0}));
  // Faces: the second part's indices are offset by the first part's 3 vertices.
  const std::vector<std::vector<uint32_t>> faces = {{0, 1, 2}, {3, 4, 5}, {5, 4, 6}};
  for (const auto& face : faces) {
    EXPECT_EQ(read_le<uint8_t>(bytes, at), 3);
    for (uint32_t index : face) EXPECT_EQ(read_le<uint32_t>(bytes, at), index);
  }
}

// Vertex colours: `red green blue` uchars after the normals (what Blender and MeshLab read),
// every part's in order; a comment of several lines is several comment lines; OBJ refuses them.
TEST(MeshExport, PlyVertexColoursFollowTheNormalsAsUchars) {
  const TwoParts data;
  const std::vector<VertexColour> c0 = {{{1, 2, 3}}, {{4, 5, 6}}, {{7, 8, 9}}};
  const std::vector<VertexColour> c1 = {
      {{255, 0, 10}}, {{20, 30, 40}}, {{0, 0, 0}}, {{9, 99, 199}}};
  std::vector<MeshExportPart> parts = data.parts();
  parts[0].colours = c0, parts[1].colours = c1;
  std::ostringstream out;
  write_ply(out, parts, "first line\nsecond line");
  const std::string bytes = out.str();
  const std::string header_end = "end_header\n";
  const std::size_t body = bytes.find(header_end) + header_end.size();
  EXPECT_EQ(bytes.substr(0, body),
            "ply\nformat binary_little_endian 1.0\ncomment first line\ncomment second line\n"
            "element vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
            "property float nx\nproperty float ny\nproperty float nz\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 3\n"
            "property list uchar uint vertex_indices\nend_header\n");
  ASSERT_EQ(bytes.size(), body + 7 * 27 + 3 * 13);
  std::vector<VertexColour> read;
  std::size_t at = body;
  for (int v = 0; v < 7; ++v) {
    at += 24;
    read.push_back(
        {read_le<uint8_t>(bytes, at), read_le<uint8_t>(bytes, at), read_le<uint8_t>(bytes, at)});
  }
  std::vector<VertexColour> expected = c0;
  expected.insert(expected.end(), c1.begin(), c1.end());
  EXPECT_EQ(read, expected);
  EXPECT_EQ(read_le<uint8_t>(bytes, at), 3) << "the faces follow";

  test::TempDir dir;
  EXPECT_THROW(write_mesh_file(dir / "posed.obj", parts), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "posed.obj"));
  parts[1].colours = {};  // some parts with colours, some without: a caller's mistake
  std::ostringstream mixed;
  EXPECT_THROW(write_ply(mixed, parts), std::logic_error);
}

TEST(MeshExport, ObjHasOneGroupPerPrimitiveWithVertexNormalFaces) {
  const TwoParts data;
  std::ostringstream out;
  write_obj(out, data.parts(), "c");
  EXPECT_EQ(out.str(),
            "# c\n"
            "o arm_skin\n"
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
            "vn 0 0 1\nvn 0 0 1\nvn 0 0 -1\n"
            "f 1//1 2//2 3//3\n"
            "o hand\n"
            "v 5 5 5\nv 6 5 5\nv 5 6 5\nv 6 6.5 5\n"
            "vn 1 0 0\nvn 0 1 0\nvn 0 0 1\nvn 0.600000024 0.800000012 0\n"
            "f 4//4 5//5 6//6\nf 6//6 5//5 7//7\n");
}

TEST(MeshExport, WritesFilesByExtensionAndNothingOnError) {
  test::TempDir dir;
  const TwoParts data;
  const auto parts = data.parts();
  write_mesh_file(dir / "posed.PLY", parts, "x");
  EXPECT_EQ(file_text(dir / "posed.PLY").rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  write_mesh_file(dir / "posed.obj", parts);
  EXPECT_EQ(file_text(dir / "posed.obj").rfind("o arm_skin\nv 0 0 0\n", 0), 0u);
  EXPECT_THROW(write_mesh_file(dir / "posed.stl", parts), InputError);
  EXPECT_THROW(write_mesh_file(dir / "missing" / "posed.ply", parts), InputError);
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 2u);  // no .stl, no temporary left behind
  EXPECT_EQ(mesh_format_for("a.Obj"), MeshFormat::kObj);
  EXPECT_FALSE(mesh_format_for("a.gltf").has_value());
}

}  // namespace
}  // namespace skinray
