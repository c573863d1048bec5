#include "scenes/gltf_accessor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "skinning/character.h"

namespace skinray::gltf {

namespace {

std::string type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
  }
  return std::to_string(type);
}

template <typename T>
T load(const unsigned char* bytes) {
  T value;
  std::memcpy(&value, bytes, sizeof(T));  // unaligned-safe
  return value;
}

void decode(const unsigned char* bytes, int component_type, int components, bool normalized,
            double* out) {
  for (int c = 0; c < components; ++c) {
    double v = 0.0;
    switch (component_type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double raw = load<int8_t>(bytes + c);
        v = normalized ? std::max(raw / 127.0, -1.0) : raw;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double raw = load<uint8_t>(bytes + c);
        v = normalized ? raw / 255.0 : raw;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double raw = load<int16_t>(bytes + 2 * c);
        v = normalized ? std::max(raw / 32767.0, -1.0) : raw;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double raw = load<uint16_t>(bytes + 2 * c);
        v = normalized ? raw / 65535.0 : raw;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_INT:
        v = load<int32_t>(bytes + 4 * c);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        v = load<uint32_t>(bytes + 4 * c);
        break;
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        v = load<float>(bytes + 4 * c);
        break;
      case TINYGLTF_COMPONENT_TYPE_DOUBLE:
        v = load<double>(bytes + 8 * c);
        break;
    }
    out[c] = v;
  }
}

}  // namespace

std::size_t accessor_bytes(std::size_t count, int component_type, int type) {
  const int component_size = tinygltf::GetComponentSizeInBytes(component_type);
  const int components = tinygltf::GetNumComponentsInType(type);
  if (component_size <= 0 || components <= 0) return 0;
  return saturating_multiply(count, std::size_t(component_size) * components);
}

InputBudget::InputBudget(std::string file, std::size_t max_decoded_bytes, std::size_t backing_bytes)
    : file_(std::move(file)),
      max_decoded_(max_decoded_bytes),
      backing_(backing_bytes),
      max_unbacked_(saturating_add(saturating_multiply(backing_bytes, 64), kMegabyte)) {}

void InputBudget::check(std::size_t decoded, std::size_t unbacked, const std::string& what) const {
  if (decoded > max_decoded_)
    throw InputError(
        file_ + ": " + what + " " + std::to_string(decoded) +
            " bytes of decoded data, more than the limit of " +
            (max_decoded_ % kMegabyte ? std::to_string(max_decoded_) + " bytes"
                                      : std::to_string(max_decoded_ / kMegabyte) + " MB"),
        InputError::Rule::kInputBudget);
  if (unbacked > max_unbacked_)
    throw InputError(file_ + ": " + what + " " + std::to_string(unbacked) +
                     " bytes of zeros (accessors without a bufferView), more than 64 times "
                     "the file and its buffers (" +
                     std::to_string(backing_) + " bytes) plus 1 MB");
}

void InputBudget::charge(std::size_t bytes, bool backed, const std::string& what) {
  decoded_ = saturating_add(decoded_, bytes);
  if (!backed) unbacked_ = saturating_add(unbacked_, bytes);
  check(decoded_, unbacked_, what + " brings the data read to");
}

void AccessorReader::fail(const std::string& what) const {
  throw InputError(file_ + ": " + what);
}

AccessorReader::Data AccessorReader::read(int index, const std::string& what,
                                          std::initializer_list<int> types,
                                          std::initializer_list<int> component_types) {
  if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
    fail(what + ": accessor " + std::to_string(index) + " does not exist (the file has " +
         std::to_string(model_.accessors.size()) + ")");
  const tinygltf::Accessor& accessor = model_.accessors[index];
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  if (std::find(types.begin(), types.end(), accessor.type) == types.end())
    fail(name + ": unexpected type " + type_name(accessor.type));
  if (component_types.size() && std::find(component_types.begin(), component_types.end(),
                                          accessor.componentType) == component_types.end())
    fail(name + ": component type " + std::to_string(accessor.componentType) +
         " is not allowed here");
  const int component_size = tinygltf::GetComponentSizeInBytes(accessor.componentType);
  const int components = tinygltf::GetNumComponentsInType(accessor.type);
  if (component_size <= 0 || components <= 0) fail(name + ": invalid component type or type");
  if (accessor.count > (std::size_t{1} << 31)) fail(name + ": count is unreasonably large");

  Data data;
  data.count = accessor.count;
  data.components = components;
  const std::size_t element_size = std::size_t(component_size) * components;
  // Sizes are checked before the allocation: a malformed count must be an error, not bad_alloc.
  Range range;
  std::size_t stride = element_size;
  std::size_t offset = accessor.byteOffset;
  const auto decoded = decoded_ ? decoded_->find(index) : DecodedAccessors::const_iterator{};
  const bool is_decoded = decoded_ && decoded != decoded_->end();
  if (is_decoded) {
    range = {decoded->second.data(), decoded->second.size(), 0};
    offset = 0;
    check_fits(range, offset, stride, accessor.count, element_size, name);
  } else if (accessor.bufferView >= 0) {
    range = view_range(accessor.bufferView, name);
    stride = range.stride ? range.stride : element_size;
    if (stride < element_size)
      fail(name + ": byteStride " + std::to_string(stride) + " is smaller than an element (" +
           std::to_string(element_size) + " bytes)");
    check_fits(range, accessor.byteOffset, stride, accessor.count, element_size, name);
  }
  if (!is_decoded) budget_.charge(accessor.count * element_size, accessor.bufferView >= 0, name);
  data.values.assign(accessor.count * components, 0.0);  // no bufferView: zeros (glTF)
  if (is_decoded || accessor.bufferView >= 0) {
    for (std::size_t e = 0; e < accessor.count; ++e)
      decode(range.bytes + offset + e * stride, accessor.componentType, components,
             accessor.normalized, &data.values[e * components]);
  }
  if (accessor.sparse.isSparse) apply_sparse(accessor, name, element_size, &data);
  for (double v : data.values)
    if (!std::isfinite(v)) fail(name + ": contains NaN or infinite values");
  return data;
}

AccessorReader::Range AccessorReader::view_range(int view_index, const std::string& name) const {
  if (view_index < 0 || view_index >= static_cast<int>(model_.bufferViews.size()))
    fail(name + ": bufferView " + std::to_string(view_index) + " does not exist");
  const tinygltf::BufferView& view = model_.bufferViews[view_index];
  if (decoded_views_)
    if (const auto it = decoded_views_->find(view_index); it != decoded_views_->end())
      return {it->second.data(), it->second.size(), view.byteStride};
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
    fail(name + ": bufferView " + std::to_string(view_index) + " names buffer " +
         std::to_string(view.buffer) + ", which does not exist");
  const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
  if (buffer.data.empty() && buffer.uri.empty())
    fail(name + ": bufferView " + std::to_string(view_index) + " names buffer " +
         std::to_string(view.buffer) + ", which has no data (no uri)");
  if (view.byteOffset > buffer.data.size() ||
      view.byteLength > buffer.data.size() - view.byteOffset)
    fail(name + ": bufferView " + std::to_string(view_index) + " (bytes " +
         std::to_string(view.byteOffset) + ".." +
         std::to_string(view.byteOffset + view.byteLength) + ") runs past the end of buffer " +
         std::to_string(view.buffer) + " (" + std::to_string(buffer.data.size()) + " bytes)");
  return {buffer.data.data() + view.byteOffset, view.byteLength, view.byteStride};
}

// Elements at offset + i * stride, i < count, each element_size bytes, lie inside the range.
void AccessorReader::check_fits(const Range& range, std::size_t offset, std::size_t stride,
                                std::size_t count, std::size_t element_size,
                                const std::string& name) const {
  if (count == 0) return;
  const bool fits = offset <= range.length && element_size <= range.length - offset &&
                    (count - 1) <= (range.length - offset - element_size) / stride;
  if (!fits)
    fail(name + ": buffer too short: " + std::to_string(count) + " elements of " +
         std::to_string(element_size) + " bytes (stride " + std::to_string(stride) + ", offset " +
         std::to_string(offset) + ") need " +
         std::to_string(offset + (count - 1) * stride + element_size) +
         " bytes, the bufferView has " + std::to_string(range.length));
}

void AccessorReader::apply_sparse(const tinygltf::Accessor& accessor, const std::string& name,
                                  std::size_t element_size, Data* data) const {
  const auto& sparse = accessor.sparse;
  const std::string sparse_name = name + " sparse";
  if (sparse.count < 0 || static_cast<std::size_t>(sparse.count) > accessor.count)
    fail(sparse_name + ": count " + std::to_string(sparse.count) + " exceeds the accessor's " +
         std::to_string(accessor.count));
  const std::size_t count = static_cast<std::size_t>(sparse.count);
  const int index_type = sparse.indices.componentType;
  const int index_size = tinygltf::GetComponentSizeInBytes(index_type);
  if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    fail(sparse_name + ": indices component type " + std::to_string(index_type) +
         " is not an unsigned integer type");
  if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
    fail(sparse_name + ": negative byteOffset");
  const Range indices = view_range(sparse.indices.bufferView, sparse_name + " indices");
  check_fits(indices, sparse.indices.byteOffset, index_size, count, index_size,
             sparse_name + " indices");
  const Range values = view_range(sparse.values.bufferView, sparse_name + " values");
  check_fits(values, sparse.values.byteOffset, element_size, count, element_size,
             sparse_name + " values");
  for (std::size_t i = 0; i < count; ++i) {
    double target = 0.0;
    decode(indices.bytes + sparse.indices.byteOffset + i * index_size, index_type, 1, false,
           &target);
    if (target >= static_cast<double>(accessor.count))
      fail(sparse_name + ": index " + std::to_string(static_cast<uint64_t>(target)) +
           " is out of range (count " + std::to_string(accessor.count) + ")");
    decode(values.bytes + sparse.values.byteOffset + i * element_size, accessor.componentType,
           data->components, accessor.normalized,
           &data->values[static_cast<std::size_t>(target) * data->components]);
  }
}

}  // namespace skinray::gltf
