// skinray bake (scenes/gltf_bake.h): the baked file keeps every original byte range, carries the
// exact influence lists as the prepared rest data has them, and the vertex shader's formula on
// those attributes alone (skinning/shaders/exact_normal.glsl, written here in double) gives
// skinray's exact normals; quantized gradients stay within their precision.
#include "scenes/gltf_bake.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/gltf_document.h"
#include "scenes/gltf_files.h"
#include "scenes/gltf_loader.h"
#include "skinning/angle_error.h"
#include "skinning/animation.h"
#include "skinning/posing.h"
#include "tests/scenes/gltf_test_file.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kArm = fs::path(SKINRAY_SOURCE_DIR) / "tests/data/compressed/arm.gltf";

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::path(SKINRAY_BINARY_DIR) / "test_output" / "gltf_bake" / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

// The committed arm as a .glb: its data-URI buffer as the BIN chunk.
fs::path arm_glb(const fs::path& folder) {
  json doc = json::parse(std::ifstream(kArm));
  const std::vector<uint8_t> bin =
      gltf::decode_data_uri(doc["buffers"][0]["uri"].get<std::string>()).bytes;
  doc["buffers"][0].erase("uri");
  const fs::path path = folder / "arm.glb";
  const std::vector<uint8_t> bytes = test::glb_container(doc, bin);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  return path;
}

struct Loaded {
  Character character;
  PreparedCharacter prepared;
};
std::unique_ptr<Loaded> load_for_bake(const fs::path& path) {
  auto loaded = std::make_unique<Loaded>();
  GltfLoadOptions options;
  options.load_textures = false;
  options.tangents = TangentGeneration::kNone;
  loaded->character = load_gltf(path.string(), options);
  loaded->prepared = prepare_character(loaded->character);
  return loaded;
}

// A file's JSON and its buffers' bytes (a .glb's BIN chunk as buffer 0).
struct Parsed {
  json doc;
  std::vector<std::vector<uint8_t>> buffers;
};
Parsed parse(const fs::path& path) {
  const std::vector<uint8_t> bytes = gltf::read_regular_file(path);
  Parsed out;
  if (std::memcmp(bytes.data(), "glTF", 4) == 0) {
    const gltf::GlbChunks chunks = gltf::split_glb(path.string(), bytes);
    out.doc = json::parse(chunks.json);
    if (chunks.bin) out.buffers.emplace_back(chunks.bin, chunks.bin + chunks.bin_length);
  } else {
    out.doc = json::parse(bytes.begin(), bytes.end());
  }
  for (std::size_t b = out.buffers.size(); b < out.doc["buffers"].size(); ++b)
    out.buffers.push_back(
        gltf::decode_data_uri(out.doc["buffers"][b]["uri"].get<std::string>()).bytes);
  return out;
}

// Accessor `index` as doubles (normalized integers decoded as glTF says), `components` each.
std::vector<double> read_accessor(const Parsed& file, int index) {
  const json& accessor = file.doc["accessors"][index];
  const json& view = file.doc["bufferViews"][accessor["bufferView"].get<int>()];
  const std::size_t count = accessor["count"],
                    offset = view.value("byteOffset", 0) + accessor.value("byteOffset", 0);
  const std::string type = accessor["type"];
  const int components = type == "SCALAR" ? 1 : type == "VEC3" ? 3 : 4;
  const int component = accessor["componentType"];
  const bool normalized = accessor.value("normalized", false);
  const uint8_t* data = file.buffers[view["buffer"].get<int>()].data() + offset;
  std::vector<double> out(count * components);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (component == test::kFloat) {
      float f;
      std::memcpy(&f, data + 4 * i, 4);
      out[i] = f;
    } else if (component == test::kUnsignedShort) {
      uint16_t u;
      std::memcpy(&u, data + 2 * i, 2);
      out[i] = u;
    } else if (component == test::kShort) {
      int16_t s;
      std::memcpy(&s, data + 2 * i, 2);
      out[i] = normalized ? std::max(s / 32767.0, -1.0) : s;
    } else if (component == test::kByte) {
      const int8_t s = static_cast<int8_t>(data[i]);
      out[i] = normalized ? std::max(s / 127.0, -1.0) : s;
    }
  }
  return out;
}

// The engine's vertex shader on the baked attributes of mesh 0 primitive 0, in double: per slot
// p_i = M_i v', v = sum w_i p_i, A = sum w_i Mbar_i, J t = A t + sum a_i (p_i - v) for the frame
// of the baked NORMAL, n = normalize(J t1 x J t2). `bones`: the skin's matrices at the pose.
std::vector<glm::dvec3> shader_normals(const Parsed& file, const std::vector<BoneMatrix>& bones) {
  const json& primitive = file.doc["meshes"][0]["primitives"][0];
  const json& exact = primitive["extras"]["skinray_exact"];
  const int sets = exact["sets"];
  const double scale = exact["gradient_scale"];
  const std::vector<double> positions = read_accessor(file, primitive["attributes"]["POSITION"]);
  const std::vector<double> normals = read_accessor(file, primitive["attributes"]["NORMAL"]);
  std::vector<std::vector<double>> joints, weights, a, b;
  for (int s = 0; s < sets; ++s) {
    const std::string n = std::to_string(s);
    joints.push_back(read_accessor(file, primitive["attributes"]["_EXACT_JOINTS_" + n]));
    weights.push_back(read_accessor(file, primitive["attributes"]["_EXACT_WEIGHTS_" + n]));
    a.push_back(read_accessor(file, primitive["attributes"]["_EXACT_A_" + n]));
    b.push_back(read_accessor(file, primitive["attributes"]["_EXACT_B_" + n]));
  }
  const std::size_t count = positions.size() / 3;
  std::vector<glm::dvec3> out(count);
  for (std::size_t v = 0; v < count; ++v) {
    const glm::dvec3 rest(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    const TangentFrame f = tangent_frame(
        glm::vec3(glm::dvec3(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2])));
    const glm::dvec3 t1(f.t1), t2(f.t2);
    glm::dvec3 p[4 * 4];
    glm::dvec3 blended(0.0), j1(0.0), j2(0.0);
    glm::dmat3 a_matrix(0.0);
    double w[16], ga[16], gb[16];
    int slots = 0;
    for (int s = 0; s < sets; ++s)
      for (int c = 0; c < 4; ++c, ++slots) {
        const BoneMatrix& m = bones[static_cast<std::size_t>(joints[s][4 * v + c])];
        glm::dmat3 bar;
        glm::dvec3 translation;
        for (int r = 0; r < 3; ++r) {
          for (int col = 0; col < 3; ++col) bar[col][r] = m.row[r][col];
          translation[r] = m.row[r][3];
        }
        p[slots] = bar * rest + translation;
        w[slots] = weights[s][4 * v + c];
        ga[slots] = scale * a[s][4 * v + c], gb[slots] = scale * b[s][4 * v + c];
        blended += w[slots] * p[slots];
        a_matrix += w[slots] * bar;
      }
    j1 = a_matrix * t1, j2 = a_matrix * t2;
    for (int i = 0; i < slots; ++i) {
      j1 += ga[i] * (p[i] - blended);
      j2 += gb[i] * (p[i] - blended);
    }
    out[v] = glm::normalize(glm::cross(j1, j2));
  }
  return out;
}

// Every byte of the original BIN chunk and every original JSON value stay; only the primitive's
// attributes and extras gain entries, NORMAL is repointed, and buffer 0 grows.
TEST(GltfBake, TheOriginalBytesAndJsonStay) {
  const fs::path folder = fresh_folder("bytes");
  const fs::path in = arm_glb(folder), out = folder / "arm_baked.glb";
  const auto loaded = load_for_bake(in);
  const BakeReport report = bake_gltf(in, loaded->character, loaded->prepared, out, {});
  EXPECT_EQ(report.primitives, 1u);
  EXPECT_EQ(report.vertices, loaded->character.parts[0].mesh.positions.size());
  const Parsed before = parse(in), after = parse(out);
  ASSERT_GE(after.buffers[0].size(), before.buffers[0].size() + report.bytes);
  EXPECT_TRUE(
      std::equal(before.buffers[0].begin(), before.buffers[0].end(), after.buffers[0].begin()));
  EXPECT_EQ(after.doc["buffers"][0]["byteLength"], after.buffers[0].size());
  for (const auto& [key, value] : before.doc.items()) {
    if (key == "buffers" || key == "meshes" || key == "bufferViews" || key == "accessors") {
      for (std::size_t i = 0; i < value.size(); ++i)
        if (key != "buffers" && key != "meshes") EXPECT_EQ(after.doc[key][i], value[i]) << key << i;
      continue;
    }
    EXPECT_EQ(after.doc[key], value) << key;
  }
  json primitive = after.doc["meshes"][0]["primitives"][0];
  const json original = before.doc["meshes"][0]["primitives"][0];
  for (const auto& [name, accessor] : original["attributes"].items())
    if (name != "NORMAL") EXPECT_EQ(primitive["attributes"][name], accessor) << name;
  for (const char* name : {"_EXACT_JOINTS_0", "_EXACT_WEIGHTS_0", "_EXACT_A_0", "_EXACT_B_0"})
    EXPECT_TRUE(primitive["attributes"].contains(name)) << name;
  EXPECT_EQ(primitive["extras"]["skinray_exact"]["influences"],
            loaded->prepared.parts[0].influence_count);
  // The baked file loads as the original does (every loader ignores _NAME attributes).
  const auto again = load_for_bake(out);
  EXPECT_EQ(again->character.parts[0].mesh.positions, loaded->character.parts[0].mesh.positions);
}

// The shader's formula on the baked attributes alone gives skinray's exact normals at a bent
// pose: to float precision with float gradients, within their step with snorm16 and snorm8.
TEST(GltfBake, TheShadersFormulaOnTheBakedDataIsTheExactNormal) {
  const fs::path folder = fresh_folder("shader");
  for (const fs::path& in : {kArm, arm_glb(folder)}) {
    const auto loaded = load_for_bake(in);
    const std::vector<NormalMethod> methods = {NormalMethod::kExact, NormalMethod::kBlended};
    const FramePose pose = sample_frame_pose(loaded->character, 0, 0.8);
    const PosedCharacter posed = pose_character(loaded->prepared, pose, methods);
    const Vec3Soa& exact = posed.parts[0].normals[method_index(NormalMethod::kExact)];
    const Vec3Soa& blended = posed.parts[0].normals[method_index(NormalMethod::kBlended)];
    for (BakePrecision precision :
         {BakePrecision::kFloat, BakePrecision::kSnorm16, BakePrecision::kSnorm8}) {
      SCOPED_TRACE(in.filename().string() + " " + bake_precision_name(precision));
      const fs::path out = folder / (std::string("baked_") + bake_precision_name(precision) +
                                     (in.extension() == ".glb" ? ".glb" : ".gltf"));
      bake_gltf(in, loaded->character, loaded->prepared, out, {.precision = precision});
      const std::vector<glm::dvec3> normals = shader_normals(parse(out), pose.part_bones[0]);
      ASSERT_EQ(normals.size(), exact.size());
      double worst = 0.0, blended_gap = 0.0;
      for (std::size_t v = 0; v < normals.size(); ++v) {
        worst = std::max(worst, angle_degrees(normals[v], glm::dvec3(exact[v])));
        blended_gap = std::max(blended_gap, angle_degrees(normals[v], glm::dvec3(blended[v])));
      }
      const double bound = precision == BakePrecision::kFloat     ? 1e-3
                           : precision == BakePrecision::kSnorm16 ? 0.01
                                                                  : 2.0;
      std::printf("%s %s: the shader's formula against exact, max %.3g deg (blended is %.3g off)\n",
                  in.filename().string().c_str(), bake_precision_name(precision), worst,
                  blended_gap);
      EXPECT_LT(worst, bound);
      EXPECT_GT(blended_gap, 5.0);  // the data is not the blended normal's
    }
  }
}

// The exact list's joints, weights and gradients are the prepared ones, slot for slot.
TEST(GltfBake, TheAttributesAreThePreparedInfluenceLists) {
  const fs::path folder = fresh_folder("lists");
  const auto loaded = load_for_bake(kArm);
  const fs::path out = folder / "arm.gltf";
  bake_gltf(kArm, loaded->character, loaded->prepared, out, {});
  const Parsed file = parse(out);
  const json& attributes = file.doc["meshes"][0]["primitives"][0]["attributes"];
  const PreparedMesh& mesh = loaded->prepared.parts[0];
  const std::vector<double> joints = read_accessor(file, attributes["_EXACT_JOINTS_0"]);
  const std::vector<double> weights = read_accessor(file, attributes["_EXACT_WEIGHTS_0"]);
  const std::vector<double> a = read_accessor(file, attributes["_EXACT_A_0"]);
  const std::vector<double> b = read_accessor(file, attributes["_EXACT_B_0"]);
  std::size_t one_ring = 0;
  for (std::size_t v = 0; v < mesh.vertex_count; ++v)
    for (int k = 0; k < 4; ++k) {
      const std::size_t at = 4 * v + k;
      if (k >= mesh.influence_count) {
        EXPECT_EQ(weights[at], 0.0);
        EXPECT_EQ(a[at], 0.0);
        continue;
      }
      const std::size_t s = k * mesh.vertex_count + v;
      EXPECT_EQ(joints[at], mesh.joint[s]);
      EXPECT_EQ(weights[at], mesh.weight[s]);
      const glm::vec2 g = slot_gradient(mesh, k, v);
      EXPECT_EQ(a[at], g.x);  // every slot stored, the implied one too
      EXPECT_EQ(b[at], g.y);
      one_ring += mesh.weight[s] == 0.0f && (g.x != 0.0f || g.y != 0.0f);
    }
  EXPECT_GT(one_ring, 0u);  // zero-weight bones of the one-ring are in the list
}

}  // namespace
}  // namespace skinray

namespace skinray {
namespace {

// The three.js module carries the shader file's text (skinning/shaders/README.md): one source.
TEST(GltfBake, TheThreeJsModuleEmbedsTheShaderFile) {
  const fs::path shaders = fs::path(SKINRAY_SOURCE_DIR) / "skinning/shaders";
  const auto text = [](const fs::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string glsl = text(shaders / "exact_normal.glsl");
  const std::string module = text(shaders / "three_exact_normals.js");
  const std::string start = "export const EXACT_NORMAL_GLSL = `";
  const std::size_t begin = module.find(start);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = module.find("`;", begin + start.size());
  ASSERT_NE(end, std::string::npos);
  ASSERT_EQ(glsl.find_first_of("`\\$"), std::string::npos);  // embedded verbatim
  EXPECT_EQ(module.substr(begin + start.size(), end - begin - start.size()), glsl);
}

}  // namespace
}  // namespace skinray

namespace skinray {
namespace {

// A .gltf whose buffer is a file beside it, baked as .glb: the file's bytes become the BIN chunk
// (no data URI in a GLB); a .glb baked as .gltf: buffer 0's data URI holds exactly its
// byteLength, not the BIN chunk's padding.
TEST(GltfBake, BuffersChangeContainerWhole) {
  const fs::path folder = fresh_folder("containers");
  json doc = json::parse(std::ifstream(kArm));
  const std::vector<uint8_t> bin =
      gltf::decode_data_uri(doc["buffers"][0]["uri"].get<std::string>()).bytes;
  doc["buffers"][0]["uri"] = "arm.bin";
  std::ofstream(folder / "arm.gltf") << doc.dump();
  std::ofstream(folder / "arm.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  const auto loaded = load_for_bake(folder / "arm.gltf");
  bake_gltf(folder / "arm.gltf", loaded->character, loaded->prepared, folder / "baked.glb", {});
  const Parsed glb = parse(folder / "baked.glb");
  EXPECT_FALSE(glb.doc["buffers"][0].contains("uri"));
  EXPECT_EQ(glb.doc["buffers"].size(), 1u);
  ASSERT_GE(glb.buffers[0].size(), bin.size());
  EXPECT_TRUE(std::equal(bin.begin(), bin.end(), glb.buffers[0].begin()));

  // Buffer 0 of a length that is no multiple of 4, as .glb, then baked back as .gltf.
  json odd = json::parse(std::ifstream(kArm));
  std::vector<uint8_t> odd_bin = bin;
  odd_bin.push_back(7);
  odd["buffers"][0].erase("uri");
  odd["buffers"][0]["byteLength"] = odd_bin.size();
  const std::vector<uint8_t> container = test::glb_container(odd, odd_bin);
  std::ofstream(folder / "odd.glb", std::ios::binary)
      .write(reinterpret_cast<const char*>(container.data()),
             static_cast<std::streamsize>(container.size()));
  const auto odd_loaded = load_for_bake(folder / "odd.glb");
  bake_gltf(folder / "odd.glb", odd_loaded->character, odd_loaded->prepared, folder / "odd.gltf",
            {});
  const Parsed gltf = parse(folder / "odd.gltf");
  EXPECT_EQ(gltf.buffers[0].size(), odd_bin.size());
  EXPECT_EQ(gltf.buffers[0], odd_bin);
}

}  // namespace
}  // namespace skinray

namespace skinray {
namespace {

// A baked file read back is checked like any data: normalized gradients without their scale, or
// an attribute of another count than the vertices, are refused naming the file.
TEST(GltfBake, BadBakedDataIsRefusedWhenRead) {
  const fs::path folder = fresh_folder("bad");
  const auto loaded = load_for_bake(kArm);
  bake_gltf(kArm, loaded->character, loaded->prepared, folder / "arm.gltf",
            {.precision = BakePrecision::kSnorm16});
  const json good = json::parse(std::ifstream(folder / "arm.gltf"));
  const auto refused = [&](const json& doc, const std::string& message) {
    std::ofstream(folder / "bad.gltf") << doc.dump();
    try {
      load_for_bake(folder / "bad.gltf");
      ADD_FAILURE() << "loaded: " << message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind((folder / "bad.gltf").string(), 0), 0u) << e.what();
    }
  };
  json no_scale = good;
  no_scale["meshes"][0]["primitives"][0]["extras"]["skinray_exact"].erase("gradient_scale");
  refused(no_scale, "need a finite positive scale");
  json short_joints = good;
  const int joints = short_joints["meshes"][0]["primitives"][0]["attributes"]["_EXACT_JOINTS_0"];
  short_joints["accessors"][joints]["count"] = 10;
  refused(short_joints, "10 values for 626 vertices");
}

}  // namespace
}  // namespace skinray
