#include "scenes/gltf_bake.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <span>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "scenes/atomic_file.h"
#include "scenes/gltf_document.h"
#include "scenes/gltf_draco.h"
#include "scenes/gltf_files.h"
#include "scenes/gltf_writer.h"
#include "skinning/base/input_error.h"
#include "skinning/base/printable.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr int kArrayBuffer = 34962;
constexpr int kFloat = 5126, kShort = 5122, kByte = 5120, kUnsignedShort = 5123;

std::string base64(std::span<const uint8_t> bytes) {
  return base64_encode(bytes.data(), bytes.size());
}

void put_u32(std::vector<uint8_t>& out, uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(value >> (8 * i)));
}

void pad_to_4(std::vector<uint8_t>& bytes, uint8_t fill) {
  while (bytes.size() % 4 != 0) bytes.push_back(fill);
}

// The appended data and the JSON objects that describe it, the buffer views offset from `base`
// (where the data starts in its buffer).
class Appender {
 public:
  Appender(Json& doc, std::size_t base, int buffer) : doc_(doc), base_(base), buffer_(buffer) {}

  // A tightly packed accessor of `count` elements of `type`, from raw little-endian values.
  template <class T>
  int add(const std::vector<T>& values, std::size_t count, const char* type, int component,
          bool normalized, Json min_max = {}) {
    pad_to_4(data_, 0);
    const std::size_t offset = data_.size();
    const auto* raw = reinterpret_cast<const uint8_t*>(values.data());
    data_.insert(data_.end(), raw, raw + values.size() * sizeof(T));
    Json& views = doc_["bufferViews"];
    if (!views.is_array()) views = Json::array();
    views.push_back({{"buffer", buffer_},
                     {"byteOffset", base_ + offset},
                     {"byteLength", values.size() * sizeof(T)},
                     {"target", kArrayBuffer}});
    Json accessor = {{"bufferView", views.size() - 1},
                     {"componentType", component},
                     {"count", count},
                     {"type", type}};
    if (normalized) accessor["normalized"] = true;
    if (min_max.is_object())
      for (auto& [key, value] : min_max.items()) accessor[key] = value;
    Json& accessors = doc_["accessors"];
    if (!accessors.is_array()) accessors = Json::array();
    accessors.push_back(accessor);
    return static_cast<int>(accessors.size() - 1);
  }
  std::vector<uint8_t>& data() { return data_; }

 private:
  Json& doc_;
  std::size_t base_;
  int buffer_;
  std::vector<uint8_t> data_;
};

// The gradient pairs as stored: float, or normalized integers of the primitive's largest
// |a|, |b| (returned as the scale; 1 for float).
template <class T>
std::vector<T> quantized(const std::vector<float>& values, float scale) {
  constexpr float top = static_cast<float>(std::numeric_limits<T>::max());
  std::vector<T> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    out[i] = static_cast<T>(std::lround(std::clamp(values[i] / scale, -1.0f, 1.0f) * top));
  return out;
}

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

const char* bake_precision_name(BakePrecision precision) {
  switch (precision) {
    case BakePrecision::kSnorm16:
      return "snorm16";
    case BakePrecision::kSnorm8:
      return "snorm8";
    case BakePrecision::kFloat:
      break;
  }
  return "float";
}

BakePrecision parse_bake_precision(const std::string& text) {
  for (BakePrecision p : {BakePrecision::kFloat, BakePrecision::kSnorm16, BakePrecision::kSnorm8})
    if (text == bake_precision_name(p)) return p;
  throw InputError("--precision " + text + ": one of float, snorm16, snorm8");
}

void check_bake_output(const fs::path& out) {
  const std::string ext = lower_extension(out);
  if (ext != ".glb" && ext != ".gltf")
    throw InputError(printable(out.string()) + ": the output must be .glb or .gltf");
}

BakeReport bake_gltf(const fs::path& in, const Character& character,
                     const PreparedCharacter& prepared, const fs::path& out,
                     const BakeOptions& options) {
  const std::string file = options.label.empty() ? in.string() : options.label;
  check_bake_output(out);
  const std::string out_ext = lower_extension(out);
  const std::vector<uint8_t> bytes = gltf::read_regular_file(in);
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  gltf::GlbChunks chunks;
  Json doc;
  try {
    if (glb) {
      chunks = gltf::split_glb(file, bytes);
      doc = Json::parse(chunks.json);
    } else {
      doc = Json::parse(bytes.begin(), bytes.end());
    }
  } catch (const Json::exception& e) {
    throw InputError(file + ": invalid JSON: " + e.what());
  }

  // What cannot be baked, refused before anything is written: skinned meshes with morph targets
  // (the baked data would miss the morph's term).
  std::vector<std::string> morph_meshes;
  for (const Part& part : character.parts)
    if (part.skin >= 0 && !part.mesh.morph_targets.empty()) {
      // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "'" + std::string.
      std::string name = "mesh " + std::to_string(part.source_mesh);
      if (!part.name.empty()) {
        name = "'";
        name += printable(part.name);
        name += "'";
      }
      if (std::find(morph_meshes.begin(), morph_meshes.end(), name) == morph_meshes.end())
        morph_meshes.push_back(name);
    }
  if (!morph_meshes.empty() && !options.ignore_morphs) {
    std::string names;
    for (const std::string& n : morph_meshes) names += (names.empty() ? "" : ", ") + n;
    throw InputError(file + ": skinned mesh(es) with morph targets: " + names +
                     ": the baked data would be the skin's exact term alone; give --ignore-morphs "
                     "to bake it so (the file's extras then say so)");
  }
  // .gltf out in another folder: the file's relative URIs would name other files.
  const fs::path in_folder = fs::weakly_canonical(fs::absolute(in)).parent_path();
  const bool same_folder = in_folder == fs::weakly_canonical(fs::absolute(out)).parent_path();
  bool external_uris = false;
  for (const char* list : {"buffers", "images"})
    if (doc.contains(list) && doc[list].is_array())
      for (const Json& item : doc[list])
        if (item.contains("uri") && item["uri"].is_string() &&
            !gltf::is_data_uri(item["uri"].get<std::string>()))
          external_uris = true;
  if (external_uris && !same_folder)
    throw InputError(file + ": its buffers or images are files beside it: write the baked file " +
                     "in the same folder (" + in_folder.string() + ")");

  // The new data: where it goes. A .glb with its own BIN chunk as buffer 0 appends to it;
  // anything else gets a buffer of its own.
  // A .gltf written as .glb: its buffer 0 (a data URI or a file) becomes the BIN chunk (a GLB
  // should not carry data URIs), the data appended to it.
  std::vector<uint8_t> embedded;
  const bool has_buffer0 =
      doc.contains("buffers") && doc["buffers"].is_array() && !doc["buffers"].empty();
  if (!glb && out_ext == ".glb" && has_buffer0 && doc["buffers"][0].contains("uri") &&
      doc["buffers"][0]["uri"].is_string()) {
    // Buffer 0's bytes, from its data URI or its file (the loader read both already).
    const std::string uri = doc["buffers"][0]["uri"].get<std::string>();
    embedded = gltf::is_data_uri(uri)
                   ? gltf::decode_data_uri(uri).bytes
                   : gltf::read_regular_file(in_folder / gltf::percent_decode(uri));
    embedded.resize(std::min<std::size_t>(embedded.size(),
                                          doc["buffers"][0].value("byteLength", std::size_t{0})));
    doc["buffers"][0].erase("uri");
    chunks.bin = embedded.data();
    chunks.bin_length = embedded.size();
  }
  const bool append_to_bin =
      out_ext == ".glb" && chunks.bin && has_buffer0 && !doc["buffers"][0].contains("uri");
  std::size_t base = 0;
  int buffer = 0;
  if (append_to_bin) {
    base = (chunks.bin_length + 3) / 4 * 4;
  } else {
    if (!doc.contains("buffers") || !doc["buffers"].is_array()) doc["buffers"] = Json::array();
    buffer = static_cast<int>(doc["buffers"].size());
  }
  Appender appender(doc, base, buffer);

  BakeReport report;
  // (mesh, primitive) baked, and those of unskinned or flat instances only: a mesh is baked
  // from its first skinned instance, wherever the traversal meets it.
  std::set<std::pair<int, int>> baked, skipped;
  for (std::size_t p = 0; p < character.parts.size(); ++p) {
    const Part& part = character.parts[p];
    const PreparedMesh& mesh = prepared.parts[p];
    const auto key = std::make_pair(part.source_mesh, part.source_primitive);
    if (part.source_mesh < 0 || baked.count(key)) continue;
    Json& primitive = doc["meshes"][part.source_mesh]["primitives"][part.source_primitive];
    if (primitive.contains("extensions") && primitive["extensions"].contains(gltf::kDracoExtension))
      throw InputError(file + ": mesh " + std::to_string(part.source_mesh) + " primitive " +
                       std::to_string(part.source_primitive) +
                       " is Draco-compressed: bake the uncompressed file, then compress it");
    if (part.skin < 0 || mesh.flat_shaded) {
      skipped.insert(key);
      continue;
    }
    baked.insert(key);
    const std::size_t n = mesh.vertex_count;
    const int position = primitive["attributes"].value("POSITION", -1);
    if (position < 0 || doc["accessors"][position].value("count", std::size_t{0}) != n)
      throw InputError(file + ": mesh " + std::to_string(part.source_mesh) + " primitive " +
                       std::to_string(part.source_primitive) +
                       ": its prepared vertices are not the file's");
    if (primitive.contains("extras") && !primitive["extras"].is_object())
      throw InputError(file + ": mesh " + std::to_string(part.source_mesh) + " primitive " +
                       std::to_string(part.source_primitive) +
                       ": its extras are not an object, so skinray_exact cannot go there");
    const int k = mesh.influence_count;
    const int sets = (k + 3) / 4;
    std::vector<float> normals(3 * n);
    for (std::size_t v = 0; v < n; ++v)
      normals[3 * v] = mesh.nx[v], normals[3 * v + 1] = mesh.ny[v], normals[3 * v + 2] = mesh.nz[v];
    primitive["attributes"]["NORMAL"] = appender.add(normals, n, "VEC3", kFloat, false);
    float largest = 0.0f;
    std::vector<std::vector<uint16_t>> joints(sets, std::vector<uint16_t>(4 * n, 0));
    std::vector<std::vector<float>> weights(sets, std::vector<float>(4 * n, 0.0f));
    std::vector<std::vector<float>> a(sets, std::vector<float>(4 * n, 0.0f)), b = a;
    for (int slot = 0; slot < k; ++slot)
      for (std::size_t v = 0; v < n; ++v) {
        const std::size_t s = static_cast<std::size_t>(slot) * n + v, at = 4 * v + slot % 4;
        joints[slot / 4][at] = mesh.joint[s];
        weights[slot / 4][at] = mesh.weight[s];
        const glm::vec2 g = slot_gradient(mesh, slot, v);
        a[slot / 4][at] = g.x, b[slot / 4][at] = g.y;
        largest = std::max({largest, std::abs(g.x), std::abs(g.y)});
      }
    const float scale =
        options.precision == BakePrecision::kFloat || largest == 0.0f ? 1.0f : largest;
    for (int set = 0; set < sets; ++set) {
      // _NAME_n (built by appending: GCC 12 warns falsely on "_" + std::to_string).
      const auto named = [set](const char* base) {
        std::string name = base;
        name += '_';
        name += std::to_string(set);
        return name;
      };
      Json& attributes = primitive["attributes"];
      attributes[named("_EXACT_JOINTS")] =
          appender.add(joints[set], n, "VEC4", kUnsignedShort, false);
      attributes[named("_EXACT_WEIGHTS")] = appender.add(weights[set], n, "VEC4", kFloat, false);
      for (const auto& [name, values] : {std::pair{"_EXACT_A", &a[set]}, {"_EXACT_B", &b[set]}}) {
        int accessor = -1;
        if (options.precision == BakePrecision::kSnorm16)
          accessor = appender.add(quantized<int16_t>(*values, scale), n, "VEC4", kShort, true);
        else if (options.precision == BakePrecision::kSnorm8)
          accessor = appender.add(quantized<int8_t>(*values, scale), n, "VEC4", kByte, true);
        else
          accessor = appender.add(*values, n, "VEC4", kFloat, false);
        attributes[named(name)] = accessor;
      }
    }
    Json exact = {{"version", 1},
                  {"influences", k},
                  {"sets", sets},
                  {"precision", bake_precision_name(options.precision)},
                  {"gradient_scale", scale},
                  {"frame",
                   "(t1, t2) of the unit NORMAL n (Duff et al. 2017): s = n.z >= 0 ? 1 : -1, "
                   "a = -1 / (s + n.z), b = n.x n.y a, t1 = (1 + s n.x^2 a, s b, -s n.x), "
                   "t2 = (b, s + n.y^2 a, -n.y)"},
                  {"normal", "normalize(J t1 x J t2), J t = A t + sum_i a_i (p_i - v)"}};
    if (!part.mesh.morph_targets.empty()) exact["morphs"] = "ignored", ++report.morph_primitives;
    primitive["extras"]["skinray_exact"] = exact;
    ++report.primitives;
    report.vertices += n;
    report.influences = std::max(report.influences, k);
    report.capped_vertices += mesh.report.capped_vertices;
    report.dropped_gradient_max =
        std::max(report.dropped_gradient_max, mesh.report.dropped_gradient_max);
  }
  for (const auto& key : skipped) report.skipped_primitives += baked.count(key) == 0;
  if (report.primitives == 0)
    throw InputError(file + ": no skinned primitive with normals to bake");

  std::vector<uint8_t>& data = appender.data();
  pad_to_4(data, 0);
  report.bytes = data.size();
  // The BIN chunk's bytes, for a .glb input (whichever output).
  std::vector<uint8_t> bin;
  if (chunks.bin) bin.assign(chunks.bin, chunks.bin + chunks.bin_length);
  if (append_to_bin) {
    pad_to_4(bin, 0);
    bin.insert(bin.end(), data.begin(), data.end());
    doc["buffers"][0]["byteLength"] = bin.size();
  } else {
    doc["buffers"].push_back({{"byteLength", data.size()},
                              {"uri", "data:application/octet-stream;base64," + base64(data)}});
    // A .glb's BIN chunk written as .gltf: buffer 0's bytes as a data URI.
    if (chunks.bin && out_ext == ".gltf" && !doc["buffers"][0].contains("uri")) {
      // The buffer's own bytes, not the chunk's padding after them.
      const std::size_t length =
          std::min<std::size_t>(bin.size(), doc["buffers"][0].value("byteLength", std::size_t{0}));
      doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," +
                                 base64(std::span<const uint8_t>(bin.data(), length));
    }
  }

  std::vector<uint8_t> output;
  if (out_ext == ".glb") {
    const std::string text = doc.dump();
    std::vector<uint8_t> json(text.begin(), text.end());
    pad_to_4(json, ' ');
    const bool with_bin = chunks.bin != nullptr;  // kept (with the data appended, or as it was)
    if (with_bin) pad_to_4(bin, 0);
    const std::size_t total = 12 + 8 + json.size() + (with_bin ? 8 + bin.size() : 0);
    if (total > UINT32_MAX) throw InputError(out.string() + ": over 4 GiB, too large for .glb");
    output.insert(output.end(), {'g', 'l', 'T', 'F'});
    put_u32(output, 2);
    put_u32(output, static_cast<uint32_t>(total));
    put_u32(output, static_cast<uint32_t>(json.size()));
    put_u32(output, 0x4E4F534Au);
    output.insert(output.end(), json.begin(), json.end());
    if (with_bin) {
      put_u32(output, static_cast<uint32_t>(bin.size()));
      put_u32(output, 0x004E4942u);
      output.insert(output.end(), bin.begin(), bin.end());
    }
  } else {
    const std::string text = doc.dump(2) + "\n";
    output.assign(text.begin(), text.end());
  }
  AtomicOutput writer(out);
  writer.write(output);
  writer.commit();
  return report;
}

}  // namespace skinray
