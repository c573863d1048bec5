#include "scenes/gltf_document.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string_view>

#include <nlohmann/json.hpp>

#include "scenes/gltf_accessor.h"
#include "skinning/base/printable.h"
#include "skinning/character.h"

namespace skinray::gltf {

namespace {

using nlohmann::json;

// tinygltf decodes this instead of each buffer; restore() puts the real bytes in its place.
constexpr const char* kPlaceholderUri = "data:application/octet-stream;base64,AA==";

uint32_t read_u32_le(const uint8_t* bytes) {
  return uint32_t(bytes[0]) | uint32_t(bytes[1]) << 8 | uint32_t(bytes[2]) << 16 |
         uint32_t(bytes[3]) << 24;
}

}  // namespace

// The GLB container's own sizes, checked so that a truncated file gets a message saying so.
GlbChunks split_glb(const std::string& file, const std::vector<uint8_t>& bytes) {
  if (bytes.size() < 20)
    throw InputError(file + ": truncated .glb: " + std::to_string(bytes.size()) +
                     " bytes, less than the 12-byte header and a chunk header");
  const uint32_t version = read_u32_le(bytes.data() + 4);
  if (version != 2)
    throw InputError(file + ": .glb container version " + std::to_string(version) +
                     " (only glTF 2.0 is supported)");
  const uint32_t length = read_u32_le(bytes.data() + 8);
  if (length > bytes.size())
    throw InputError(file + ": truncated .glb: the header says " + std::to_string(length) +
                     " bytes, the file has " + std::to_string(bytes.size()));
  const uint64_t json_length = read_u32_le(bytes.data() + 12);
  if (read_u32_le(bytes.data() + 16) != 0x4E4F534Au)
    throw InputError(file + ": .glb: the first chunk is not JSON");
  if (20 + json_length > length)
    throw InputError(file + ": truncated .glb: the JSON chunk (" + std::to_string(json_length) +
                     " bytes) runs past the end of the file");
  GlbChunks chunks;
  chunks.json = {reinterpret_cast<const char*>(bytes.data()) + 20, json_length};
  const uint64_t bin_header = 20 + json_length;
  if (bin_header + 8 <= length) {
    const uint64_t bin_length = read_u32_le(bytes.data() + bin_header);
    if (bin_header + 8 + bin_length > length) {
      // A JSON chunk length that is too short puts the next chunk's header inside the JSON text.
      if (!json::accept(chunks.json))
        throw InputError(file + ": .glb: the JSON chunk's length (" + std::to_string(json_length) +
                         " bytes) ends inside its JSON text: the chunk header is wrong");
      throw InputError(file + ": truncated .glb: the BIN chunk (" + std::to_string(bin_length) +
                       " bytes) runs past the end of the file");
    }
    if (read_u32_le(bytes.data() + bin_header + 4) == 0x004E4942u) {
      chunks.bin = bytes.data() + bin_header + 8;
      chunks.bin_length = bin_length;
    }
  }
  return chunks;
}

namespace {

// Refuses JSON nested deeper than kMaxJsonNesting before any parser sees it: one linear pass
// counting brackets outside strings. (nlohmann's parse callback could count depth too, but it
// rescans each array at every element's end: quadratic in a long array.)
void check_nesting(const std::string& file, std::string_view text) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;  // the escaped character cannot end the string
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonNesting)
        throw InputError(file + ": JSON nested deeper than " + std::to_string(kMaxJsonNesting) +
                         " levels (arrays and objects) is refused");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

// `what` names the text in messages: "" (the file) or a GLB's JSON chunk.
json parse_json(const std::string& file, std::string_view text, const std::string& what = "") {
  check_nesting(file, text);
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    // Messages start with "[json.exception.parse_error.101] ".
    std::string why = e.what();
    if (const std::size_t end = why.find("] "); why.starts_with("[json.") && end != why.npos)
      why = why.substr(end + 2);
    // Where, not what: the bytes of a file that does not parse are not echoed.
    if (const std::size_t bytes = why.find("; last read: "); bytes != why.npos) why.resize(bytes);
    throw InputError(file + ": not a valid glTF 2.0 file: invalid JSON" + what + ": " +
                     printable(why));
  }
}

const json* member(const json& object, const char* key);  // below

// The glTF properties tinygltf reads into an int by a plain cast (2^32 + 3 would read as 3, a
// scene root of 2^32 as node 0); so are the values of a primitive's "attributes" and of each of
// its morph "targets". The byte offsets, lengths, strides and counts it reads as size_t.
bool read_as_int(std::string_view key) {
  static constexpr std::string_view kKeys[] = {
      "buffer",   "bufferView", "camera",   "children", "componentType",
      "height",   "index",      "indices",  "input",    "inverseBindMatrices",
      "joints",   "magFilter",  "material", "mesh",     "minFilter",
      "mode",     "node",       "nodes",    "output",   "sampler",
      "scene",    "skeleton",   "skin",     "source",   "target",
      "texCoord", "width",      "wrapR",    "wrapS",    "wrapT"};
  return std::find(std::begin(kKeys), std::end(kKeys), key) != std::end(kKeys);
}

// `path`, or with index >= 0 its element `index`, names the value in the message.
void check_int(const std::string& file, const json& value, const std::string& path,
               long long index = -1) {
  const bool fits = value.is_number_unsigned()
                        ? value.get<uint64_t>() <= uint64_t(std::numeric_limits<int>::max())
                        : value.get<int64_t>() >= std::numeric_limits<int>::min() &&
                              value.get<int64_t>() <= std::numeric_limits<int>::max();
  if (!fits)
    throw InputError(file + ": " + path + (index >= 0 ? "[" + std::to_string(index) + "]" : "") +
                     ": " + value.dump() +
                     " is outside the 32-bit range of a glTF index or enum (at most " +
                     std::to_string(std::numeric_limits<int>::max()) + ")");
}

// A sparse accessor's count and its two byteOffsets, which tinygltf reads as int there (and as
// size_t elsewhere, so the keys are not read_as_int's).
void check_sparse_integers(const std::string& file, const json& sparse, const std::string& path) {
  if (const json* count = member(sparse, "count"); count && count->is_number_integer())
    check_int(file, *count, path + ".count");
  for (const char* part : {"indices", "values"}) {
    const json* offset =
        member(sparse, part) ? member(*member(sparse, part), "byteOffset") : nullptr;
    if (offset && offset->is_number_integer())
      check_int(file, *offset, path + "." + part + ".byteOffset");
  }
}

// Refuses, before tinygltf narrows them, integers that an int cannot hold in the properties it
// reads as int (read_as_int), everywhere but inside "extras" (the file's own data). `ints`: the
// object's members are all such properties (attributes, morph targets, and an
// EXT_meshopt_compression object, whose counts and lengths tinygltf keeps as an int Value).
void check_narrowed_integers(const std::string& file, const json& object, const std::string& path,
                             bool ints) {
  for (const auto& [key, value] : object.items()) {
    if (key == "extras") continue;
    const std::string at = path.empty() ? key : path + "." + key;
    const bool narrowed = ints || read_as_int(key);
    if (value.is_number_integer() && narrowed) check_int(file, value, at);
    if (key == "sparse" && value.is_object()) check_sparse_integers(file, value, at);
    if (value.is_object())
      check_narrowed_integers(file, value, at,
                              key == "attributes" || key == "EXT_meshopt_compression");
    if (!value.is_array()) continue;
    for (std::size_t i = 0; i < value.size(); ++i) {
      const json& element = value[i];
      if (element.is_number_integer() && narrowed) check_int(file, element, at, (long long)i);
      if (element.is_object())
        check_narrowed_integers(file, element, at + "[" + std::to_string(i) + "]",
                                key == "targets");
    }
  }
}

// A non-negative integer (glTF's integer properties), however the JSON number is stored.
bool as_size(const json* value, std::size_t* out) {
  if (!value) return false;
  if (value->is_number_unsigned()) return *out = value->get<uint64_t>(), true;
  if (value->is_number_integer()) {
    const int64_t v = value->get<int64_t>();
    return v >= 0 && (*out = static_cast<std::size_t>(v), true);
  }
  if (value->is_number_float()) {
    const double v = value->get<double>();
    if (!(v >= 0 && v < 1.8e19) || v != static_cast<double>(static_cast<uint64_t>(v))) return false;
    return *out = static_cast<std::size_t>(v), true;
  }
  return false;
}

bool as_index(const json* value, int* out) {
  std::size_t v = 0;
  if (!as_size(value, &v) || v > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return false;
  return *out = static_cast<int>(v), true;
}

const json* member(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

json* array_member(json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() || !it->is_array() ? nullptr : &*it;
}

std::string string_member(const json& object, const char* key) {
  const json* value = member(object, key);
  return value && value->is_string() ? value->get<std::string>() : std::string();
}

int type_code(const std::string& type) {
  if (type == "SCALAR") return TINYGLTF_TYPE_SCALAR;
  if (type == "VEC2") return TINYGLTF_TYPE_VEC2;
  if (type == "VEC3") return TINYGLTF_TYPE_VEC3;
  if (type == "VEC4") return TINYGLTF_TYPE_VEC4;
  if (type == "MAT2") return TINYGLTF_TYPE_MAT2;
  if (type == "MAT3") return TINYGLTF_TYPE_MAT3;
  if (type == "MAT4") return TINYGLTF_TYPE_MAT4;
  return -1;
}

// Sums what the accessors declare (each once) and hides bufferView-less indices from tinygltf.
// The accessors a KHR_draco_mesh_compression primitive's data backs (its indices and the
// attributes the extension names): without a bufferView, yet no zeros.
std::vector<bool> draco_backed_accessors(json& doc, std::size_t accessor_count) {
  std::vector<bool> backed(accessor_count, false);
  auto mark = [&](const json* index) {
    int a = -1;
    if (as_index(index, &a) && a < static_cast<int>(accessor_count)) backed[a] = true;
  };
  json* meshes = array_member(doc, "meshes");
  for (std::size_t m = 0; meshes && m < meshes->size(); ++m) {
    json* primitives = array_member((*meshes)[m], "primitives");
    for (std::size_t p = 0; primitives && p < primitives->size(); ++p) {
      const json& primitive = (*primitives)[p];
      const json* extensions = member(primitive, "extensions");
      const json* draco = extensions ? member(*extensions, "KHR_draco_mesh_compression") : nullptr;
      const json* names = draco ? member(*draco, "attributes") : nullptr;
      const json* attributes = member(primitive, "attributes");
      if (!names || !names->is_object() || !attributes) continue;
      mark(member(primitive, "indices"));
      for (const auto& name : names->items()) mark(member(*attributes, name.key().c_str()));
    }
  }
  return backed;
}

void scan_accessors(json& doc, Document* out) {
  json* accessors = array_member(doc, "accessors");
  if (!accessors) return;
  const std::vector<bool> draco_backed = draco_backed_accessors(doc, accessors->size());
  for (std::size_t a = 0; a < accessors->size(); ++a) {
    const json& accessor = (*accessors)[a];
    std::size_t count = 0;
    int component_type = 0;
    if (!as_size(member(accessor, "count"), &count) ||
        !as_index(member(accessor, "componentType"), &component_type))
      continue;  // tinygltf refuses it before anything is decoded
    const std::size_t bytes =
        accessor_bytes(count, component_type, type_code(string_member(accessor, "type")));
    out->decoded_bytes = saturating_add(out->decoded_bytes, bytes);
    if (!member(accessor, "bufferView") && !draco_backed[a])
      out->unbacked_bytes = saturating_add(out->unbacked_bytes, bytes);
  }
  json* meshes = array_member(doc, "meshes");
  for (std::size_t m = 0; meshes && m < meshes->size(); ++m) {
    json* primitives = array_member((*meshes)[m], "primitives");
    for (std::size_t p = 0; primitives && p < primitives->size(); ++p) {
      json& primitive = (*primitives)[p];
      int indices = -1;
      if (!as_index(member(primitive, "indices"), &indices) ||
          indices >= static_cast<int>(accessors->size()) ||
          member((*accessors)[indices], "bufferView"))
        continue;
      out->hidden_indices.push_back({static_cast<int>(m), static_cast<int>(p), indices});
      primitive.erase("indices");
    }
  }
}

// Resolves every image URI (refusing those the folder rules refuse); reads nothing.
void scan_images(json& doc, const UriResolver& files, Document* out) {
  json* images = array_member(doc, "images");
  if (!images) return;
  for (std::size_t i = 0; i < images->size(); ++i) {
    json& image = (*images)[i];
    ImageSource source;
    source.name = string_member(image, "name");
    source.mime_type = string_member(image, "mimeType");
    if (!as_index(member(image, "bufferView"), &source.buffer_view)) source.buffer_view = -1;
    if (json* uri = image.is_object() && image.contains("uri") ? &image["uri"] : nullptr;
        uri && uri->is_string() && source.buffer_view < 0) {
      if (is_data_uri(uri->get_ref<const std::string&>())) {
        source.data_uri = std::move(uri->get_ref<std::string&>());
        source.uri = source.data_uri.substr(0, source.data_uri.find(','));
      } else {
        source.uri = uri->get<std::string>();
        source.file = files.resolve(source.uri, "image " + std::to_string(i));
      }
    }
    out->images.push_back(std::move(source));
  }
  doc.erase("images");
}

// Buffer `i`'s byteLength; `what` names it in messages.
std::size_t buffer_length(const json& buffer, const std::string& file, const std::string& what) {
  std::size_t length = 0;
  if (!buffer.is_object()) throw InputError(file + ": " + what + " is not a JSON object");
  if (!as_size(member(buffer, "byteLength"), &length))
    throw InputError(file + ": " + what + ": byteLength is missing or not an integer >= 0");
  return length;
}

// The buffer's uri, or null (a data URI may be megabytes: not copied).
const std::string* buffer_uri(const json& buffer) {
  const json* uri = member(buffer, "uri");
  return uri && uri->is_string() ? &uri->get_ref<const std::string&>() : nullptr;
}

// Resolves every external buffer URI (refusing those the folder rules refuse) and counts the
// bytes they back; reads nothing.
void scan_buffers(const json& doc, const UriResolver& files, Document* out) {
  const json* buffers = member(doc, "buffers");
  for (std::size_t i = 0; buffers && buffers->is_array() && i < buffers->size(); ++i) {
    const std::string what = "buffer " + std::to_string(i);
    const std::size_t length = buffer_length((*buffers)[i], files.model().string(), what);
    const std::string* uri = buffer_uri((*buffers)[i]);
    if (!uri || uri->empty() || is_data_uri(*uri)) continue;  // in the file already
    files.resolve(*uri, what);
    out->backing_bytes = saturating_add(out->backing_bytes, length);
  }
}

// Reads every buffer (byteLength bytes) and replaces it, in `doc`, by a placeholder.
void read_buffers(json& doc, const UriResolver& files, const GlbChunks* glb, Document* out) {
  json* buffers = array_member(doc, "buffers");
  const std::string file = files.model().string();
  for (std::size_t i = 0; buffers && i < buffers->size(); ++i) {
    json& buffer = (*buffers)[i];
    const std::string what = "buffer " + std::to_string(i);
    const std::size_t length = buffer_length(buffer, file, what);
    const std::string* uri = buffer_uri(buffer);
    std::vector<uint8_t> data;
    std::string kept_uri;  // what restore() puts back: the accessor reader tells "no uri"
    if (uri && is_data_uri(*uri)) {
      try {
        data = decode_data_uri(*uri).bytes;
      } catch (const std::invalid_argument& e) {
        files.fail(what, *uri, std::string("invalid data URI: ") + e.what());
      }
      if (data.size() < length)
        files.fail(what, *uri,
                   "the data URI holds " + std::to_string(data.size()) +
                       " bytes, byteLength says " + std::to_string(length));
      data.resize(length);
      kept_uri = "data:";
    } else if (uri && !uri->empty()) {
      data = files.read(*uri, length, what);
      kept_uri = *uri;
    } else if (glb && i == 0 && glb->bin) {  // the GLB's own BIN chunk
      if (length > glb->bin_length)
        throw InputError(file + ": " + what + ": byteLength " + std::to_string(length) +
                         " is more than the BIN chunk's " + std::to_string(glb->bin_length) +
                         " bytes");
      data.assign(glb->bin, glb->bin + length);
    }  // else no data: valid while nothing reads it
    out->buffers.push_back(std::move(data));
    out->buffer_uris.push_back(std::move(kept_uri));
    buffer["byteLength"] = 1;
    buffer["uri"] = kPlaceholderUri;
  }
}

}  // namespace

Document read_document(const std::vector<uint8_t>& bytes, const UriResolver& files,
                       std::size_t max_decoded_bytes) {
  const std::string file = files.model().string();
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  GlbChunks glb;
  if (binary) glb = split_glb(file, bytes);
  json doc = binary ? parse_json(file, glb.json,
                                 " in the JSON chunk (" + std::to_string(glb.json.size()) +
                                     " bytes by its header)")
                    : parse_json(file, std::string_view(reinterpret_cast<const char*>(bytes.data()),
                                                        bytes.size()));
  if (!doc.is_object())
    throw InputError(file + ": not a valid glTF 2.0 file: the JSON is not an object");
  check_narrowed_integers(file, doc, "", false);

  Document out;
  out.backing_bytes = bytes.size();
  scan_buffers(doc, files, &out);
  scan_images(doc, files, &out);
  scan_accessors(doc, &out);
  // Before any buffer is read or accessor decoded.
  InputBudget(file, max_decoded_bytes, out.backing_bytes)
      .check(out.decoded_bytes, out.unbacked_bytes, "the accessors declare");
  read_buffers(doc, files, binary ? &glb : nullptr, &out);
  out.tinygltf_json = doc.dump(-1, ' ', false, json::error_handler_t::replace);
  return out;
}

void restore(Document& document, tinygltf::Model* model) {
  if (model->buffers.size() != document.buffers.size())
    throw std::logic_error("tinygltf read a different number of buffers");
  for (std::size_t i = 0; i < document.buffers.size(); ++i) {
    model->buffers[i].data = std::move(document.buffers[i]);
    model->buffers[i].uri = document.buffer_uris[i];
  }
  for (const Document::HiddenIndices& hidden : document.hidden_indices)
    model->meshes.at(hidden.mesh).primitives.at(hidden.primitive).indices = hidden.accessor;
}

}  // namespace skinray::gltf
