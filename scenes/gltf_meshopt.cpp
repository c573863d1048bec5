#include "scenes/gltf_meshopt.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include <meshoptimizer.h>

#include "skinning/character.h"

namespace skinray::gltf {

namespace {

// The extension's properties of one bufferView, checked.
struct CompressedView {
  int buffer = -1;
  std::size_t byte_offset = 0, byte_length = 0, byte_stride = 0, count = 0;
  std::string mode, filter = "NONE";
};

class ViewDecoder {
 public:
  ViewDecoder(const tinygltf::Model& model, const std::string& file, int view)
      : model_(model),
        prefix_(file + ": bufferView " + std::to_string(view) + ": " + kMeshoptExtension + " ") {}

  [[noreturn]] void fail(const std::string& what) const { throw InputError(prefix_ + what); }

  CompressedView parse(const tinygltf::Value& extension) const {
    if (!extension.IsObject()) fail("is not a JSON object");
    CompressedView out;
    std::size_t buffer = 0;
    read_size(extension, "buffer", true, &buffer);
    if (buffer >= model_.buffers.size())
      fail("buffer " + std::to_string(buffer) + " does not exist (the file has " +
           std::to_string(model_.buffers.size()) + ")");
    out.buffer = static_cast<int>(buffer);
    read_size(extension, "byteOffset", false, &out.byte_offset);
    read_size(extension, "byteLength", true, &out.byte_length);
    read_size(extension, "byteStride", true, &out.byte_stride);
    read_size(extension, "count", true, &out.count);
    out.mode = read_string(extension, "mode", true);
    if (extension.Has("filter")) out.filter = read_string(extension, "filter", false);
    return out;
  }

  // Checks what the decoders assert (meshoptimizer checks them with assert() only), and that
  // accessors will step through the decoded bytes by the stride they were encoded with.
  void check(const CompressedView& view, std::size_t view_stride) const {
    const std::string stride = "byteStride " + std::to_string(view.byte_stride);
    if (view.mode == "ATTRIBUTES") {
      if (view.byte_stride == 0 || view.byte_stride > 256 || view.byte_stride % 4)
        fail("mode ATTRIBUTES: " + stride + " is not a multiple of 4 in 4..256");
      if (view_stride && view_stride != view.byte_stride)
        fail(stride + " differs from the bufferView's own, " + std::to_string(view_stride));
    } else if (view.mode == "TRIANGLES" || view.mode == "INDICES") {
      if (view.byte_stride != 2 && view.byte_stride != 4)
        fail("mode " + view.mode + ": " + stride + " is not 2 or 4");
      if (view.mode == "TRIANGLES" && view.count % 3)
        fail("mode TRIANGLES: count " + std::to_string(view.count) + " is not a multiple of 3");
    } else {
      fail("mode '" + view.mode + "' is not ATTRIBUTES, TRIANGLES or INDICES");
    }
    if (view.filter == "NONE") return;
    if (view.mode != "ATTRIBUTES")
      fail("filter " + view.filter + " with mode " + view.mode + " (filters need ATTRIBUTES)");
    if (view.filter == "OCTAHEDRAL") {
      if (view.byte_stride != 4 && view.byte_stride != 8)
        fail("filter OCTAHEDRAL: " + stride + " is not 4 or 8");
    } else if (view.filter == "QUATERNION") {
      if (view.byte_stride != 8) fail("filter QUATERNION: " + stride + " is not 8");
    } else if (view.filter != "EXPONENTIAL") {
      fail("filter '" + view.filter + "' is not NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
    }
  }

  const unsigned char* source(const CompressedView& view) const {
    const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
    if (view.byte_offset > buffer.data.size() ||
        view.byte_length > buffer.data.size() - view.byte_offset)
      fail("bytes " + std::to_string(view.byte_offset) + ".." +
           std::to_string(view.byte_offset + view.byte_length) + " run past the end of buffer " +
           std::to_string(view.buffer) + " (" + std::to_string(buffer.data.size()) + " bytes)");
    if (view.byte_length == 0) fail("byteLength is 0: no compressed stream");
    return buffer.data.data() + view.byte_offset;
  }

  // The codec's header byte names its stream kind and version: a newer version is refused by
  // name rather than as a corrupt stream.
  void check_version(const CompressedView& view, unsigned char header) const {
    const bool vertex = view.mode == "ATTRIBUTES";
    const int kind = header >> 4, version = header & 0x0F;
    const int expected_kind = vertex ? 0xA : view.mode == "TRIANGLES" ? 0xE : 0xD;
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", header);
    if (kind != expected_kind)
      fail("mode " + view.mode + ": the stream's header byte " + byte + " is not a meshopt " +
           (vertex                     ? "vertex"
            : view.mode == "TRIANGLES" ? "index"
                                       : "index sequence") +
           " stream");
    if (vertex && version > 0)
      fail("vertex codec version " + std::to_string(version) +
           " needs a newer meshoptimizer than this build's 0.18, which decodes version 0 only");
    if (!vertex && version > 1)
      fail("index codec version " + std::to_string(version) +
           " is newer than meshoptimizer 0.18 decodes (versions 0 and 1)");
  }

  std::vector<uint8_t> decode(const CompressedView& view, const unsigned char* stream) const {
    std::vector<uint8_t> out(view.count * view.byte_stride);
    int result = 0;
    if (view.mode == "ATTRIBUTES")
      result = meshopt_decodeVertexBuffer(out.data(), view.count, view.byte_stride, stream,
                                          view.byte_length);
    else if (view.mode == "TRIANGLES")
      result = meshopt_decodeIndexBuffer(out.data(), view.count, view.byte_stride, stream,
                                         view.byte_length);
    else
      result = meshopt_decodeIndexSequence(out.data(), view.count, view.byte_stride, stream,
                                           view.byte_length);
    if (result != 0)
      fail("mode " + view.mode + ": the " + std::to_string(view.byte_length) +
           "-byte stream does not decode to " + std::to_string(view.count) + " elements of " +
           std::to_string(view.byte_stride) + " bytes (corrupt or truncated; meshoptimizer " +
           "returned " + std::to_string(result) + ")");
    if (view.filter == "OCTAHEDRAL")
      meshopt_decodeFilterOct(out.data(), view.count, view.byte_stride);
    else if (view.filter == "QUATERNION")
      meshopt_decodeFilterQuat(out.data(), view.count, view.byte_stride);
    else if (view.filter == "EXPONENTIAL")
      meshopt_decodeFilterExp(out.data(), view.count, view.byte_stride);
    return out;
  }

 private:
  // A non-negative integer property (tinygltf keeps big ones as doubles).
  void read_size(const tinygltf::Value& object, const char* key, bool required,
                 std::size_t* out) const {
    if (!object.Has(key)) {
      if (required) fail(std::string(key) + " is missing");
      return;
    }
    const tinygltf::Value& value = object.Get(key);
    const double number = value.IsNumber() ? value.GetNumberAsDouble() : -1.0;
    if (!(number >= 0 && number <= double(std::numeric_limits<uint32_t>::max())) ||
        number != std::floor(number))
      fail(std::string(key) + " is not an integer in 0..2^32-1");
    *out = static_cast<std::size_t>(number);
  }

  std::string read_string(const tinygltf::Value& object, const char* key, bool required) const {
    if (!object.Has(key) || !object.Get(key).IsString()) {
      if (required || object.Has(key)) fail(std::string(key) + " is missing or not a string");
      return {};
    }
    return object.Get(key).Get<std::string>();
  }

  const tinygltf::Model& model_;
  std::string prefix_;
};

}  // namespace

DecodedViews decode_meshopt_views(const tinygltf::Model& model, const std::string& file,
                                  InputBudget& budget) {
  DecodedViews decoded;
  for (std::size_t v = 0; v < model.bufferViews.size(); ++v) {
    // Its Khronos successor (gltfpack -cz) writes vertex codec version 1 streams: refused by name
    // rather than as a view whose fallback buffer has no data.
    if (model.bufferViews[v].extensions.count("KHR_meshopt_compression"))
      throw InputError(file + ": bufferView " + std::to_string(v) +
                       ": KHR_meshopt_compression is not supported (this build's meshoptimizer "
                       "0.18 decodes EXT_meshopt_compression with vertex codec version 0)");
    const auto it = model.bufferViews[v].extensions.find(kMeshoptExtension);
    if (it == model.bufferViews[v].extensions.end()) continue;
    const ViewDecoder decoder(model, file, static_cast<int>(v));
    const CompressedView view = decoder.parse(it->second);
    decoder.check(view, model.bufferViews[v].byteStride);
    const unsigned char* stream = decoder.source(view);
    decoder.check_version(view, stream[0]);
    // Before the allocation: a few bytes of stream can declare gigabytes.
    budget.charge(saturating_multiply(view.count, view.byte_stride), true,
                  "bufferView " + std::to_string(v) + " (" + kMeshoptExtension + ", decoded)");
    decoded.emplace(static_cast<int>(v), decoder.decode(view, stream));
  }
  return decoded;
}

}  // namespace skinray::gltf
