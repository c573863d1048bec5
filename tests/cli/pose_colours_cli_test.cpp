// `pose --error-colors METHOD`: PLY vertex colours of the method's angle to exact, read back and
// checked against the angles of a pose made here through the library, coloured as the stills'
// error views colour them (the same map, scale rule and 8-bit sRGB encoding).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/images/colormap.h"
#include "renderer/images/image.h"
#include "renderer/images/image_output.h"
#include "scenes/character_request.h"
#include "skinning/angle_error.h"
#include "skinning/posing.h"
#include "skinning/rest_preparation.h"
#include "tests/cli/cli_runner.h"

namespace skinray::test {
namespace {

namespace fs = std::filesystem;

// What the test reads of a binary PLY of pose --error-colors: the header's comment lines and
// the vertices' colours (x y z nx ny nz floats, then red green blue uchars).
struct PlyColours {
  std::vector<std::string> comments;
  std::vector<std::array<uint8_t, 3>> colours;
};

PlyColours read_ply_colours(const fs::path& path) {
  const std::string bytes = read_file(path);
  const std::size_t body = bytes.find("end_header\n") + std::strlen("end_header\n");
  std::istringstream header(bytes.substr(0, body));
  PlyColours ply;
  std::size_t vertices = 0;
  std::vector<std::string> properties;
  bool in_vertex = false;
  for (std::string line; std::getline(header, line);) {
    if (line.starts_with("comment ")) ply.comments.push_back(line.substr(8));
    if (line.starts_with("element ")) {
      in_vertex = line.starts_with("element vertex ");
      if (in_vertex) vertices = std::stoul(line.substr(15));
    }
    if (in_vertex && line.starts_with("property ")) properties.push_back(line.substr(9));
  }
  EXPECT_EQ(properties,
            (std::vector<std::string>{"float x", "float y", "float z", "float nx", "float ny",
                                      "float nz", "uchar red", "uchar green", "uchar blue"}));
  constexpr std::size_t kStride = 6 * 4 + 3;
  EXPECT_GE(bytes.size(), body + vertices * kStride);
  for (std::size_t v = 0; v < vertices && body + (v + 1) * kStride <= bytes.size(); ++v) {
    const char* c = bytes.data() + body + v * kStride + 24;
    ply.colours.push_back({uint8_t(c[0]), uint8_t(c[1]), uint8_t(c[2])});
  }
  return ply;
}

// eq2's angle to exact per vertex, every part in order, of the built-in arm at its most bent
// pose: posed here, as pose writes the parts.
std::vector<double> eq2_angles_of_bent_arm() {
  CharacterRequest request;
  request.scene = "arm";
  request.resolution = 16;
  request.time_rule = TimeRule::kBent;
  LoadedCharacter loaded = load_character(request);
  const PreparedCharacter prepared = prepare_character(loaded.character, loaded.prepare_options);
  resolve_worst_time(loaded, prepared);
  const NormalMethod methods[] = {NormalMethod::kExact, NormalMethod::kEq2};
  const PosedCharacter posed = pose_at(prepared, loaded.animation, loaded.time, methods);
  std::vector<double> angles;
  for (const PosedPart& part : posed.parts) {
    const Vec3Soa& eq2 = part.normals[method_index(NormalMethod::kEq2)];
    const Vec3Soa& exact = part.normals[method_index(NormalMethod::kExact)];
    for (std::size_t v = 0; v < eq2.size(); ++v)
      angles.push_back(angle_degrees(glm::dvec3(eq2[v]), glm::dvec3(exact[v])));
  }
  return angles;
}

// The error views' automatic top, written out: the nearest-rank 99th percentile, rounded up to
// 1, 2 or 5 times a power of ten, at least 1 degree.
double auto_top(std::vector<double> angles) {
  std::sort(angles.begin(), angles.end());
  const double p99 = angles[std::size_t(std::ceil(0.99 * angles.size())) - 1];
  const double decade = std::pow(10.0, std::floor(std::log10(p99)));
  double top = 10.0 * decade;
  for (double step : {1.0, 2.0, 5.0})
    if (step * decade >= p99) {
      top = step * decade;
      break;
    }
  return std::max(top, 1.0);
}

// The colour a still's error-view pixel of `angle` has: the map at angle / top, 8-bit sRGB.
std::array<uint8_t, 3> still_colour(double angle, double top) {
  Image pixel(1, 1, Colormap()(float(angle) * (1.0f / float(top))));
  const Srgb8Pixels codes = encode_srgb8(pixel);
  return {codes[0], codes[1], codes[2]};
}

TEST(PoseColoursCli, VertexColoursAreTheStillsColoursOfEachVertexsError) {
  const fs::path folder = fresh_test_folder();
  const std::vector<double> angles = eq2_angles_of_bent_arm();
  const double top = auto_top(angles);
  for (const auto& [options, expected_top] :
       std::vector<std::pair<std::string, double>>{{"", top}, {" --error-max 30", 30.0}}) {
    const fs::path ply = folder / "arm.ply";
    const CliRun run = run_skinray(
        "pose --scene arm --resolution 16 --time bent --error-colors "
        "eq2" +
        options + " --out " + ply.string());
    ASSERT_EQ(run.exit_code, 0) << run.all();
    const PlyColours read = read_ply_colours(ply);
    ASSERT_EQ(read.colours.size(), angles.size());
    std::size_t differing = 0, coloured = 0;
    for (std::size_t v = 0; v < angles.size(); ++v) {
      differing += read.colours[v] != still_colour(angles[v], expected_top);
      coloured += read.colours[v] != still_colour(0.0, expected_top);
    }
    EXPECT_EQ(differing, 0u) << options;
    EXPECT_GT(coloured, angles.size() / 20) << "the bent arm's joint has error";
    char scale[64];
    std::snprintf(scale, sizeof scale, "eq2 vs exact, 0..%g degrees", expected_top);
    ASSERT_EQ(read.comments.size(), 2u);
    EXPECT_TRUE(read.comments[1].starts_with(std::string("skinray error colours: ") + scale))
        << read.comments[1];
    EXPECT_NE(read.comments[1].find("colormap viridis"), std::string::npos);
    EXPECT_NE(read.comments[0].find("normals: eq2"), std::string::npos) << read.comments[0];
  }
  EXPECT_GT(top, 1.0);
}

TEST(PoseColoursCli, UnknownMethodExactObjAndRestAreRefusedBeforeWriting) {
  const fs::path folder = fresh_test_folder();
  const std::string pose = "pose --scene arm --resolution 16 --time bent ";
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"--error-colors phong --out " + (folder / "a.ply").string(),
       "--error-colors phong: unknown method (one of exact, eq2, eq3, blended, recomputed"},
      {"--error-colors exact --out " + (folder / "a.ply").string(),
       "--error-colors exact: exact is what the error is measured against (zero everywhere); "
       "give one of the other methods: eq2, eq3, blended or recomputed"},
      {"--error-colors eq2 --out " + (folder / "a.obj").string(),
       "OBJ has no vertex colours (write .ply for --error-colors)"},
      {"--rest --error-colors eq2 --out " + (folder / "a.ply").string(),
       "the bind pose (--rest) has no error to colour"},
      {"--method eq2 --error-max 30 --out " + (folder / "a.ply").string(),
       "--error-max: sets the scale of --error-colors"},
  };
  for (const auto& c : cases) {
    const CliRun run = run_skinray(pose + c.arguments);
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.all();
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.arguments << "\n" << run.err;
  }
  EXPECT_EQ(files_in(folder), std::vector<std::string>{});
}

}  // namespace
}  // namespace skinray::test
