// The files a glTF model names (buffer and image URIs), read under the rules that keep an
// untrusted model inside its own folder: relative URIs (percent-decoded) resolve against the
// model's folder only; `..` that leaves it, absolute paths, symbolic links that point out of
// it and schemes other than `data:` are refused; the current directory is never searched.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "skinning/base/input_error.h"

namespace skinray::gltf {

// Resolves and reads the URIs of one model. Errors are InputError naming the model, the URI
// (as written in the file, never the bytes it names) and why.
class UriResolver {
 public:
  // `allow_outside`: lift the folder rule (absolute paths, `..` and links leaving the
  // folder are then allowed); schemes other than data: stay refused.
  UriResolver(std::filesystem::path model, bool allow_outside);

  // The file a non-data URI names; `what` ("buffer 0") labels the messages.
  std::filesystem::path resolve(const std::string& uri, const std::string& what) const;

  // The first `length` bytes of the file `uri` names ("too short" when it has fewer).
  std::vector<uint8_t> read(const std::string& uri, std::size_t length,
                            const std::string& what) const;
  // The whole file `uri` names.
  std::vector<uint8_t> read_all(const std::string& uri, const std::string& what) const;

  const std::filesystem::path& model() const { return model_; }

  // Throws InputError "<model>: <what> uri '<uri, shortened>': <why>".
  [[noreturn]] void fail(const std::string& what, const std::string& uri, const std::string& why,
                         InputError::Rule rule = InputError::Rule::kNone) const;

 private:
  std::filesystem::path model_;
  std::filesystem::path folder_;  // canonical
  bool allow_outside_;
};

// "data:" (any case) starts the URI.
bool is_data_uri(const std::string& uri);

// The bytes of a `data:[<media type>];base64,<data>` URI, and its media type.
// Throws std::invalid_argument saying what is wrong ("no ';base64,'", "character '#' at 17 is
// not base64"); callers add the file and the URI's owner.
struct DataUri {
  std::string media_type;
  std::vector<uint8_t> bytes;
};
DataUri decode_data_uri(const std::string& uri);

// `path` lies in `folder` or below; both canonical (links resolved, "." and ".." folded).
bool is_inside(const std::filesystem::path& path, const std::filesystem::path& folder);

// RFC 3986 percent-decoding ('+' stays '+'); throws std::invalid_argument on a malformed
// escape or an encoded NUL.
std::string percent_decode(const std::string& text);

// A regular file's bytes (at most `max_length` of them). InputError "<path>: no such file",
// "<path>: not a regular file (a FIFO, a device or a folder)", "<path>: cannot read the file".
std::vector<uint8_t> read_regular_file(const std::filesystem::path& path,
                                       std::size_t max_length = SIZE_MAX);

}  // namespace skinray::gltf
