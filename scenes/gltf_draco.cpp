#include "scenes/gltf_draco.h"

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>

#include "skinning/base/input_error.h"

namespace skinray::gltf {

namespace {

// The counts a Draco mesh stream declares ahead of its data, read here so that they are
// checked and charged before libdraco allocates for them. Bitstream 2.x, as draco's
// point_cloud_decoder.cc, mesh_sequential_decoder.cc and mesh_edgebreaker_decoder_impl.cc
// read it: "DRACO", version major and minor, encoder type (1: mesh), method (0: sequential,
// 1: edgebreaker), 16-bit flags; then the connectivity's counts as varints.
struct DracoCounts {
  uint64_t faces = 0;
  uint64_t vertices = 0;  // sequential: points; edgebreaker: connectivity vertices
  bool edgebreaker = false;
};

class StreamReader {
 public:
  StreamReader(const unsigned char* bytes, std::size_t length) : bytes_(bytes), length_(length) {}
  std::optional<uint8_t> byte() {
    if (at_ >= length_) return std::nullopt;
    return bytes_[at_++];
  }
  // Draco's varint: 7 bits a byte, low first, the high bit saying another follows (uint32).
  std::optional<uint64_t> varint() {
    uint64_t value = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      const auto b = byte();
      if (!b) return std::nullopt;
      value |= uint64_t(*b & 0x7f) << shift;
      if (!(*b & 0x80)) return value <= UINT32_MAX ? std::optional(value) : std::nullopt;
    }
    return std::nullopt;
  }
  bool skip(std::size_t n) {
    if (n > length_ - at_) return false;
    at_ += n;
    return true;
  }

 private:
  const unsigned char* bytes_;
  std::size_t length_, at_ = 0;
};

// Empty string when the header is readable, else why not.
std::string read_counts(const unsigned char* bytes, std::size_t length, DracoCounts* counts) {
  if (length < 11 || std::memcmp(bytes, "DRACO", 5) != 0) return "not Draco data (no DRACO header)";
  const int major = bytes[5], minor = bytes[6], encoder_type = bytes[7], method = bytes[8];
  const int flags = bytes[9] | bytes[10] << 8;
  if (major != 2 || minor > 2)
    return "Draco bitstream version " + std::to_string(major) + "." + std::to_string(minor) +
           " is not supported (2.0 to 2.2)";
  if (encoder_type != 1) return "the Draco data is not a triangle mesh (a point cloud)";
  if (method > 1) return "unknown Draco encoding method " + std::to_string(method);
  if (flags & 0x8000) return "Draco metadata is not supported";
  StreamReader stream(bytes + 11, length - 11);
  std::optional<uint64_t> vertices, faces;
  if (method == 0) {
    faces = stream.varint();
    vertices = stream.varint();
  } else {
    // traversal decoder type; before 2.2, a 32-bit count of new vertices
    if (!stream.byte() || (minor < 2 && !stream.skip(4))) return "truncated Draco header";
    vertices = stream.varint();
    faces = stream.varint();
  }
  if (!vertices || !faces) return "truncated or invalid Draco header";
  counts->faces = *faces;
  counts->vertices = *vertices;
  counts->edgebreaker = method == 1;
  return "";
}

// The glTF component type whose values a Draco attribute of `type` holds (0: none).
int component_type_of(draco::DataType type) {
  switch (type) {
    case draco::DT_INT8:
      return TINYGLTF_COMPONENT_TYPE_BYTE;
    case draco::DT_UINT8:
      return TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    case draco::DT_INT16:
      return TINYGLTF_COMPONENT_TYPE_SHORT;
    case draco::DT_UINT16:
      return TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    case draco::DT_UINT32:
      return TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    case draco::DT_FLOAT32:
      return TINYGLTF_COMPONENT_TYPE_FLOAT;
    default:
      return 0;
  }
}

}  // namespace

DecodedAccessors decode_draco_primitive(const tinygltf::Model& model,
                                        const tinygltf::Primitive& primitive,
                                        const std::string& label, const AccessorReader& reader) {
  const auto extension = primitive.extensions.find(kDracoExtension);
  if (extension == primitive.extensions.end()) return {};
  const std::string name = label + " " + kDracoExtension;
  auto fail = [&](const std::string& what) {
    throw InputError(reader.file() + ": " + name + ": " + what);
  };
  const tinygltf::Value& value = extension->second;
  const tinygltf::Value& view = value.Get("bufferView");
  const tinygltf::Value& ids = value.Get("attributes");
  if (!value.IsObject() || !view.IsInt() || !ids.IsObject())
    fail("needs a bufferView and an attributes object");
  const auto range = reader.view_range(view.GetNumberAsInt(), name);

  auto accessor = [&](int index, const std::string& what) -> const tinygltf::Accessor& {
    if (index < 0 || index >= static_cast<int>(model.accessors.size()))
      fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model.accessors[index];
    if (accessor_bytes(a.count, a.componentType, a.type) == 0 && a.count)
      fail(what + ": accessor " + std::to_string(index) + " has an invalid type");
    return a;
  };
  if (primitive.indices < 0) fail("the primitive has no indices accessor for the Draco faces");
  const tinygltf::Accessor& indices = accessor(primitive.indices, "indices");
  if (indices.type != TINYGLTF_TYPE_SCALAR ||
      (indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
       indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
       indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
    fail("indices: not unsigned integer scalars");
  struct Wanted {
    std::string attribute;
    int accessor, id;
  };
  std::vector<Wanted> wanted;
  std::optional<std::size_t> point_count;  // the attributes' accessor count
  std::size_t decoded_bytes = accessor_bytes(indices.count, indices.componentType, indices.type);
  for (const std::string& attribute : ids.Keys()) {
    const tinygltf::Value& id = ids.Get(attribute);
    const auto it = primitive.attributes.find(attribute);
    if (!id.IsInt() || id.GetNumberAsInt() < 0)
      fail("attribute " + attribute + ": its Draco id is not a non-negative integer");
    if (it == primitive.attributes.end())
      fail("attribute " + attribute + " is not among the primitive's attributes");
    const tinygltf::Accessor& a = accessor(it->second, attribute);
    if (point_count && *point_count != a.count)
      fail(attribute + ": " + std::to_string(a.count) + " elements, other attributes have " +
           std::to_string(*point_count));
    point_count = a.count;
    decoded_bytes = saturating_add(decoded_bytes, accessor_bytes(a.count, a.componentType, a.type));
    wanted.push_back({attribute, it->second, id.GetNumberAsInt()});
  }
  if (!point_count) fail("names no attributes");

  DracoCounts counts;
  if (const std::string why = read_counts(range.bytes, range.length, &counts); !why.empty())
    fail(why);
  // The extension compresses `attributes` and `indices` only: morph targets stay plain
  // accessors, which must follow the decoded points. Sequential encoding keeps the points in
  // the encoder's order (gltf-transform and Blender use it for primitives with targets);
  // edgebreaker reorders them, and nothing in the file says whether its targets were reordered
  // too, so such a primitive is refused rather than morphed with misplaced deltas.
  if (counts.edgebreaker && !primitive.targets.empty())
    fail(
        "morph targets with edgebreaker-encoded Draco data, which reorders the vertices: the "
        "targets' order is unknown, refused (sequential encoding keeps it)");
  if (saturating_multiply(counts.faces, 3) != indices.count)
    fail("the Draco data holds " + std::to_string(counts.faces) +
         " triangles, the indices accessor " + std::to_string(indices.count) + " indices");
  // Draco splits vertices along attribute seams: at most three points a triangle.
  if (counts.vertices > 3 * counts.faces || *point_count > 3 * counts.faces)
    fail("the Draco data's " + std::to_string(counts.vertices) + " vertices or the accessors' " +
         std::to_string(*point_count) + " points exceed three per triangle (" +
         std::to_string(counts.faces) + " triangles)");
  // The arrays made here, and libdraco's own while it decodes: its mesh holds them again, with
  // a corner table of a few integers per corner.
  reader.budget().charge(decoded_bytes, true, name + " decoded data");
  reader.budget().charge(saturating_add(decoded_bytes, saturating_multiply(indices.count, 32)),
                         true, name + " decoder");

  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(range.bytes), range.length);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) fail("bad Draco data: " + decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (mesh->num_faces() != counts.faces || mesh->num_points() != *point_count)
    fail("decoded " + std::to_string(mesh->num_faces()) + " triangles and " +
         std::to_string(mesh->num_points()) + " points, the accessors declare " +
         std::to_string(counts.faces) + " and " + std::to_string(*point_count));

  DecodedAccessors out;
  std::vector<unsigned char>& index_bytes = out[primitive.indices];
  const int index_size = tinygltf::GetComponentSizeInBytes(indices.componentType);
  const uint64_t index_limit = index_size == 4 ? UINT32_MAX : (uint64_t{1} << (8 * index_size));
  if (*point_count > index_limit)
    fail(std::to_string(*point_count) + " points do not fit the indices' component type");
  index_bytes.resize(indices.count * index_size);
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const uint32_t index = mesh->face(f)[c].value();
      std::memcpy(&index_bytes[(3 * f.value() + c) * index_size], &index, index_size);  // LE
    }
  for (const Wanted& w : wanted) {
    const tinygltf::Accessor& a = model.accessors[w.accessor];
    const draco::PointAttribute* attribute = mesh->GetAttributeByUniqueId(w.id);
    if (!attribute) fail(w.attribute + ": the Draco data has no attribute " + std::to_string(w.id));
    const int components = tinygltf::GetNumComponentsInType(a.type);
    if (attribute->num_components() != components)
      fail(w.attribute + ": the Draco attribute has " +
           std::to_string(attribute->num_components()) + " components, the accessor " +
           std::to_string(components));
    const std::size_t element = accessor_bytes(1, a.componentType, a.type);
    std::vector<unsigned char>& bytes = out[w.accessor];
    bytes.resize(*point_count * element);
    const int draco_type = component_type_of(attribute->data_type());
    for (draco::PointIndex p(0); p < mesh->num_points(); ++p) {
      unsigned char* to = &bytes[p.value() * element];
      if (draco_type == a.componentType) {
        std::memcpy(to, attribute->GetAddressOfMappedIndex(p), element);
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        float values[4] = {};  // components <= 4: the accessor is an attribute
        if (components > 4 || !attribute->ConvertValue<float>(attribute->mapped_index(p), values))
          fail(w.attribute + ": the Draco values do not convert to the accessor's floats");
        std::memcpy(to, values, element);
      } else {
        fail(w.attribute + ": the Draco attribute's data type " +
             std::to_string(attribute->data_type()) + " is not the accessor's component type " +
             std::to_string(a.componentType));
      }
    }
  }
  for (std::size_t t = 0; t < primitive.targets.size(); ++t)
    for (const auto& [attribute, index] : primitive.targets[t])
      if (accessor(index, "target " + std::to_string(t) + " " + attribute).count != *point_count)
        fail("morph target " + std::to_string(t) + " " + attribute + ": " +
             std::to_string(model.accessors[index].count) + " elements for the " +
             std::to_string(*point_count) + " decoded points");
  return out;
}

}  // namespace skinray::gltf
