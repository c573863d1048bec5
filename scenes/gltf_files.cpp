#include "scenes/gltf_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "skinning/character.h"

namespace skinray::gltf {

namespace fs = std::filesystem;

namespace {

bool is_data(const std::string& uri);

// URIs appear in messages as written, shortened: a data URI may be megabytes long (and its
// bytes are no use in a message); a path is shown whole unless absurdly long.
std::string shown(const std::string& uri) {
  const std::size_t limit = is_data(uri) ? 80 : 1024;
  return uri.size() <= limit ? uri : uri.substr(0, limit) + "...";
}

const char* file_kind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

// Reads at most `max_length` bytes of a regular file into `out`; returns "" or why it failed.
// The type is checked on the opened descriptor (O_NONBLOCK: opening a FIFO must not wait for
// a writer), so what was checked is what is read.
std::string read_file(const fs::path& path, std::size_t max_length, std::vector<uint8_t>* out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    return errno == ENOENT || errno == ENOTDIR
               ? "no such file"
               : std::string("cannot open: ") + std::strerror(errno);
  struct stat st {};
  std::string error;
  if (::fstat(fd, &st) != 0) {
    error = std::string("cannot stat: ") + std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    error = std::string("not a regular file (") + file_kind(st.st_mode) + ")";
  } else {
    const std::size_t size =
        std::min<std::size_t>(static_cast<std::size_t>(st.st_size), max_length);
    out->resize(size);
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::read(fd, out->data() + done, size - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error = n < 0 ? std::string("cannot read: ") + std::strerror(errno)
                      : "the file shrank while it was read";
        break;
      }
      done += static_cast<std::size_t>(n);
    }
  }
  ::close(fd);
  return error;
}

int base64_value(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+' || c == '-') return 62;  // '-' and '_': the URL-safe alphabet
  if (c == '/' || c == '_') return 63;
  return -1;
}

bool is_data(const std::string& uri) {
  static constexpr char kData[] = "data:";
  return uri.size() >= 5 && std::equal(uri.begin(), uri.begin() + 5, kData, kData + 5,
                                       [](char a, char b) { return std::tolower(a) == b; });
}

}  // namespace

bool is_inside(const fs::path& path, const fs::path& folder) {
  auto p = path.begin();
  for (auto f = folder.begin(); f != folder.end(); ++f, ++p) {
    if (f->empty()) continue;  // the trailing "" of "/a/b/"
    if (p == path.end() || *p != *f) return false;
  }
  return true;
}

bool is_data_uri(const std::string& uri) {
  return is_data(uri);
}

DataUri decode_data_uri(const std::string& uri) {
  const std::size_t comma = uri.find(',');
  if (!is_data_uri(uri) || comma == std::string::npos)
    throw std::invalid_argument("no ',' before the data");
  std::string header = uri.substr(5, comma - 5);
  std::string lower = header;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  constexpr std::string_view kBase64 = ";base64";
  if (!lower.ends_with(kBase64))
    throw std::invalid_argument("not base64 (no ';base64' before the ',')");
  DataUri out;
  out.media_type = header.substr(0, header.size() - kBase64.size());
  const std::size_t start = comma + 1;
  std::size_t end = uri.size();
  while (end > start && uri[end - 1] == '=' && uri.size() - end < 2) --end;
  if ((end - start) % 4 == 1) throw std::invalid_argument("base64 data of impossible length");
  out.bytes.reserve((end - start) / 4 * 3 + 2);
  uint32_t bits = 0;
  int held = 0;
  for (std::size_t i = start; i < end; ++i) {
    const int value = base64_value(static_cast<unsigned char>(uri[i]));
    if (value < 0) {
      const unsigned char c = static_cast<unsigned char>(uri[i]);
      char shown_char[8];
      std::snprintf(shown_char, sizeof shown_char, std::isprint(c) ? "'%c'" : "0x%02x", c);
      throw std::invalid_argument(std::string("character ") + shown_char + " at position " +
                                  std::to_string(i - start) + " of the data is not base64");
    }
    bits = bits << 6 | static_cast<uint32_t>(value);
    if ((held += 6) >= 8) {
      held -= 8;
      out.bytes.push_back(static_cast<uint8_t>(bits >> held));
    }
  }
  return out;
}

std::string percent_decode(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size() || !std::isxdigit(static_cast<unsigned char>(text[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(text[i + 2])))
      throw std::invalid_argument("malformed percent-escape at position " + std::to_string(i));
    const char c = static_cast<char>(std::stoi(text.substr(i + 1, 2), nullptr, 16));
    if (c == '\0') throw std::invalid_argument("an encoded NUL (%00)");
    out += c;
    i += 2;
  }
  return out;
}

std::vector<uint8_t> read_regular_file(const fs::path& path, std::size_t max_length) {
  std::vector<uint8_t> bytes;
  const std::string error = read_file(path, max_length, &bytes);
  if (!error.empty()) throw InputError(path.string() + ": " + error);
  return bytes;
}

UriResolver::UriResolver(fs::path model, bool allow_outside)
    : model_(std::move(model)), allow_outside_(allow_outside) {
  const fs::path folder = model_.has_parent_path() ? model_.parent_path() : fs::path(".");
  std::error_code error;
  folder_ = fs::canonical(folder, error);
  if (error) folder_ = fs::absolute(folder).lexically_normal();
}

void UriResolver::fail(const std::string& what, const std::string& uri, const std::string& why,
                       InputError::Rule rule) const {
  throw InputError(model_.string() + ": " + what + " uri '" + shown(uri) + "': " + why, rule);
}

fs::path UriResolver::resolve(const std::string& uri, const std::string& what) const {
  if (uri.empty()) fail(what, uri, "empty URI");
  // RFC 3986: a scheme is ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) before the first ':'.
  const std::size_t colon = uri.find(':');
  if (colon != std::string::npos && colon < uri.find_first_of("/?#") &&
      std::isalpha(static_cast<unsigned char>(uri[0])) &&
      std::all_of(uri.begin(), uri.begin() + colon, [](unsigned char c) {
        return std::isalnum(c) || c == '+' || c == '-' || c == '.';
      }))
    fail(what, uri,
         "the scheme '" + uri.substr(0, colon) +
             ":' is not supported (only data: URIs and paths relative to the model)");
  if (uri.starts_with("//")) fail(what, uri, "a network-path reference is not supported");
  std::string decoded;
  try {
    decoded = percent_decode(uri);
  } catch (const std::invalid_argument& e) {
    fail(what, uri, e.what());
  }
  const fs::path relative(decoded);
  constexpr InputError::Rule outside = InputError::Rule::kModelFolder;
  if (relative.is_absolute()) {
    if (!allow_outside_)
      fail(what, uri, "an absolute path; URIs must stay in the model's folder", outside);
    return relative.lexically_normal();
  }
  int depth = 0;
  for (const fs::path& part : relative) {
    if (part == "..") {
      if (--depth < 0 && !allow_outside_)
        fail(what, uri, "'..' leaves the model's folder " + folder_.string(), outside);
    } else if (!part.empty() && part != ".") {
      ++depth;
    }
  }
  const fs::path target = folder_ / relative;
  if (allow_outside_) return target.lexically_normal();
  // Symbolic links are followed as the system will: where they lead must be in the folder.
  std::error_code error;
  const fs::path real = fs::weakly_canonical(target, error);
  if (error) fail(what, uri, "cannot resolve it: " + error.message());
  if (!is_inside(real, folder_))
    fail(what, uri,
         "leads (through a symbolic link) to " + real.string() + ", outside the model's folder " +
             folder_.string(),
         InputError::Rule::kModelFolder);
  return real;
}

std::vector<uint8_t> UriResolver::read(const std::string& uri, std::size_t length,
                                       const std::string& what) const {
  const fs::path path = resolve(uri, what);
  std::vector<uint8_t> bytes;
  const std::string error = read_file(path, length, &bytes);
  if (!error.empty()) fail(what, uri, path.string() + ": " + error);
  if (bytes.size() < length)
    fail(what, uri,
         path.string() + " has " + std::to_string(bytes.size()) + " bytes, byteLength says " +
             std::to_string(length));
  return bytes;
}

std::vector<uint8_t> UriResolver::read_all(const std::string& uri, const std::string& what) const {
  const fs::path path = resolve(uri, what);
  std::vector<uint8_t> bytes;
  const std::string error = read_file(path, SIZE_MAX, &bytes);
  if (!error.empty()) fail(what, uri, path.string() + ": " + error);
  return bytes;
}

}  // namespace skinray::gltf
