// Bounds-checked glTF accessor reading, under a budget of decoded bytes: the file is
// untrusted input, and a few hundred bytes of JSON can declare gigabytes of data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace skinray::gltf {

inline constexpr std::size_t kMegabyte = std::size_t{1} << 20;

// Sizes the file declares can overflow: they saturate instead.
inline std::size_t saturating_add(std::size_t a, std::size_t b) {
  std::size_t sum = 0;
  return __builtin_add_overflow(a, b, &sum) ? SIZE_MAX : sum;
}
inline std::size_t saturating_multiply(std::size_t a, std::size_t b) {
  std::size_t product = 0;
  return __builtin_mul_overflow(a, b, &product) ? SIZE_MAX : product;
}

// Bytes of decoded data one accessor holds: count * components * component size, as the file
// declares them (saturating; 0 for an unknown type).
std::size_t accessor_bytes(std::size_t count, int component_type, int type);

// Limits on decoded data: all of it at most `max_decoded_bytes`; data that no file bytes back
// (accessors without a bufferView are zeros) at most 64 times the bytes of the file and its
// buffers plus 1 MB. Throws InputError naming `file`.
class InputBudget {
 public:
  InputBudget(std::string file, std::size_t max_decoded_bytes, std::size_t backing_bytes);

  // Refuses totals over the limits (`what` says which data they are).
  void check(std::size_t decoded, std::size_t unbacked, const std::string& what) const;
  // Adds one read to the running totals (reads repeat: a mesh per instance), then checks.
  void charge(std::size_t bytes, bool backed, const std::string& what);

  std::size_t max_unbacked_bytes() const { return max_unbacked_; }

 private:
  std::string file_;
  std::size_t max_decoded_;
  std::size_t backing_;
  std::size_t max_unbacked_;
  std::size_t decoded_ = 0, unbacked_ = 0;
};

// Accessors whose data a decoder produced (KHR_draco_mesh_compression), by accessor index: each
// element tightly packed in the accessor's componentType and type.
using DecodedAccessors = std::map<int, std::vector<unsigned char>>;

// Reads glTF accessors into plain numbers, checking every byte range against the bufferView
// and buffer sizes, and charging each read to the budget before decoding it.
class AccessorReader {
 public:
  // `decoded_views`: the bytes of compressed bufferViews by index (gltf_meshopt.h), read in
  // place of their buffers'.
  AccessorReader(const tinygltf::Model& model, std::string file, InputBudget& budget,
                 const std::map<int, std::vector<uint8_t>>* decoded_views = nullptr)
      : model_(model), file_(std::move(file)), budget_(budget), decoded_views_(decoded_views) {}

  struct Data {
    std::size_t count = 0;
    int components = 0;
    std::vector<double> values;  // count * components, normalized integers already in [0,1]
    double at(std::size_t element, int component) const {
      return values[element * components + component];
    }
  };

  // `what` names the use ("mesh 'Body' primitive 0 POSITION") for error messages.
  // `types` lists the allowed TINYGLTF_TYPE_*; `component_types` the allowed component types
  // (empty: any).
  Data read(int index, const std::string& what, std::initializer_list<int> types,
            std::initializer_list<int> component_types = {});

  // The bytes of bufferView `view` (checked against its buffer); `what` labels errors.
  struct Range {
    const unsigned char* bytes = nullptr;  // start of the bufferView
    std::size_t length = 0;
    std::size_t stride = 0;  // 0: tightly packed
  };
  Range view_range(int view, const std::string& what) const;

  // This reader, reading the accessors in `decoded` from there (their decoder charged the
  // budget) instead of from their bufferViews; `decoded` must outlive it.
  AccessorReader with_decoded(const DecodedAccessors* decoded) const {
    AccessorReader reader = *this;
    reader.decoded_ = decoded;
    return reader;
  }
  InputBudget& budget() const { return budget_; }
  const std::string& file() const { return file_; }

 private:
  [[noreturn]] void fail(const std::string& what) const;
  void check_fits(const Range& range, std::size_t offset, std::size_t stride, std::size_t count,
                  std::size_t element_size, const std::string& name) const;
  void apply_sparse(const tinygltf::Accessor& accessor, const std::string& name,
                    std::size_t element_size, Data* data) const;

  const tinygltf::Model& model_;
  std::string file_;
  InputBudget& budget_;
  const DecodedAccessors* decoded_ = nullptr;
  const std::map<int, std::vector<uint8_t>>* decoded_views_;
};

}  // namespace skinray::gltf
