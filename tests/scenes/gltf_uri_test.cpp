// Buffer and image URIs stay in the model's folder: `..` leaving it, absolute paths, links
// leading out and schemes other than data: are refused (unless allowed), the current
// directory is never searched, and the message names the model, the URI and why.
#include <sys/stat.h>

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "tests/scenes/gltf_model.h"

namespace skinray {
namespace {

namespace fs = std::filesystem;
using test::GltfFile;
using test::TempDir;

std::string load_error(const fs::path& path, const GltfLoadOptions& options = {}) {
  try {
    load_gltf(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(loaded)";
}

// The model at dir/a/b/m.gltf; its buffer, a valid .bin, at dir/a/b/`bin` (which may leave
// the folder: "../../outside.bin" is dir/outside.bin).
struct NestedModel {
  TempDir dir;
  fs::path folder = dir / "a/b";
  fs::path model = folder / "m.gltf";
  NestedModel() { fs::create_directories(folder); }
  void write(const std::string& uri, const std::string& bin_at = "") {
    test::make_two_bone_model().write_gltf(model, bin_at.empty() ? uri : bin_at);
    if (!bin_at.empty()) {  // the .bin was written at bin_at; the file names `uri`
      std::ifstream in(model);
      std::string json((std::istreambuf_iterator<char>(in)), {});
      const std::string quoted = "\"" + bin_at + "\"";
      json.replace(json.find(quoted), quoted.size(), nlohmann::json(uri).dump());
      std::ofstream(model) << json;
    }
  }
  std::string canonical_folder() const { return fs::canonical(folder).string(); }
  std::string refused(const std::string& uri, const std::string& why) const {
    return model.string() + ": buffer 0 uri '" + uri + "': " + why;
  }
};

TEST(GltfUri, RefusalsNameTheirRuleSoTheCommandLineCanNameItsOption) {
  NestedModel m;
  m.write("../../outside.bin");
  try {
    load_gltf(m.model);
    FAIL() << "an outside URI must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.rule(), InputError::Rule::kModelFolder);
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << "no flag in " << e.what();
  }
}

TEST(GltfUri, DotDotLeavingTheFolderIsRefused) {
  NestedModel m;
  m.write("../../outside.bin");
  ASSERT_TRUE(fs::exists(m.dir / "outside.bin"));
  EXPECT_EQ(load_error(m.model), m.refused("../../outside.bin", "'..' leaves the model's folder " +
                                                                    m.canonical_folder()));
}

TEST(GltfUri, PercentEncodedDotDotIsRefused) {
  NestedModel m;
  m.write("%2E%2e/%2e%2E/outside.bin", "../../outside.bin");
  EXPECT_EQ(load_error(m.model),
            m.refused("%2E%2e/%2e%2E/outside.bin",
                      "'..' leaves the model's folder " + m.canonical_folder()));
}

TEST(GltfUri, DotDotThatStaysInsideAndPercentEncodingResolve) {
  NestedModel m;
  fs::create_directories(m.folder / "sub");
  m.write("sub/../my%20data+1.bin", "my data+1.bin");  // '+' is not a space in a URI
  EXPECT_EQ(load_gltf(m.model).parts.size(), 2u);
}

TEST(GltfUri, AbsolutePathIsRefused) {
  NestedModel m;
  const std::string absolute = (m.dir / "outside.bin").string();
  m.write(absolute, "../../outside.bin");
  EXPECT_EQ(load_error(m.model),
            m.refused(absolute, "an absolute path; URIs must stay in the model's folder"));
}

// Neither opened nor quoted: the message holds the URI and the reason, never the file's bytes.
TEST(GltfUri, EtcPasswdIsNeitherReadNorQuoted) {
  NestedModel m;
  std::string up;
  for (const auto& part : fs::canonical(m.folder)) up += part == "/" ? "" : "../";
  for (const std::string& uri : {up + "etc/passwd", std::string("/etc/passwd")}) {
    m.write(uri, "m.bin");
    const std::string error = load_error(m.model);
    EXPECT_NE(error.find(m.model.string() + ": buffer 0 uri '" + uri + "': "), std::string::npos)
        << error;
    EXPECT_EQ(error.find("root:"), std::string::npos) << error;
  }
}

TEST(GltfUri, SchemesOtherThanDataAreRefused) {
  NestedModel m;
  const std::pair<std::string, std::string> uris[] = {{"file:///etc/passwd", "file"},
                                                      {"http://example.com/m.bin", "http"},
                                                      {"HTTPS://example.com/m.bin", "HTTPS"},
                                                      {"c:/m.bin", "c"}};
  for (const auto& [uri, scheme] : uris) {
    m.write(uri, "m.bin");
    EXPECT_EQ(load_error(m.model),
              m.refused(uri, "the scheme '" + scheme +
                                 ":' is not supported (only data: URIs and paths relative to "
                                 "the model)"));
  }
}

// Changes the current directory for one scope.
class InDirectory {
 public:
  explicit InDirectory(const fs::path& path) : previous_(fs::current_path()) {
    fs::current_path(path);
  }
  ~InDirectory() { fs::current_path(previous_); }

 private:
  fs::path previous_;
};

TEST(GltfUri, TheCurrentDirectoryIsNeverSearched) {
  NestedModel m;
  m.write("m.bin");
  fs::create_directories(m.dir / "cwd");
  fs::rename(m.folder / "m.bin", m.dir / "cwd" / "m.bin");
  const InDirectory in_cwd(m.dir / "cwd");
  EXPECT_EQ(load_error(m.model), m.refused("m.bin", m.canonical_folder() + "/m.bin: no such file"));
}

TEST(GltfUri, LinksLeadingOutOfTheFolderAreRefused) {
  NestedModel m;
  m.write("link.bin", "../../outside.bin");
  fs::create_symlink(m.dir / "outside.bin", m.folder / "link.bin");
  const std::string outside = fs::canonical(m.dir / "outside.bin").string();
  EXPECT_EQ(load_error(m.model),
            m.refused("link.bin", "leads (through a symbolic link) to " + outside +
                                      ", outside the model's folder " + m.canonical_folder()));
  // A linked folder, and a link inside that climbs out through "..".
  fs::create_directory_symlink(m.dir.path(), m.folder / "up");
  m.write("up/outside.bin", "../../outside.bin");
  EXPECT_NE(load_error(m.model).find("outside the model's folder"), std::string::npos);
  // Lexically inside (folder/<name>/outside.bin), but the system resolves "up" first.
  const std::string through = "up/../" + m.dir.path().filename().string() + "/outside.bin";
  m.write(through, "../../outside.bin");
  EXPECT_EQ(load_error(m.model),
            m.refused(through, "leads (through a symbolic link) to " + outside +
                                   ", outside the model's folder " + m.canonical_folder()));
}

TEST(GltfUri, LinksInsideTheFolderResolve) {
  NestedModel m;
  m.write("alias.bin", "real.bin");
  fs::create_symlink("real.bin", m.folder / "alias.bin");
  EXPECT_EQ(load_gltf(m.model).parts.size(), 2u);
}

TEST(GltfUri, AllowOutsideUrisLiftsTheFolderRuleOnly) {
  NestedModel m;
  GltfLoadOptions allow;
  allow.allow_outside_uris = true;
  m.write("../../outside.bin");
  EXPECT_EQ(load_gltf(m.model, allow).parts.size(), 2u);
  m.write((m.dir / "outside.bin").string(), "../../outside.bin");
  EXPECT_EQ(load_gltf(m.model, allow).parts.size(), 2u);
  fs::create_symlink(m.dir / "outside.bin", m.folder / "link.bin");
  m.write("link.bin", "../../outside.bin");
  EXPECT_EQ(load_gltf(m.model, allow).parts.size(), 2u);
  m.write("http://example.com/m.bin", "m.bin");
  EXPECT_NE(load_error(m.model, allow).find("the scheme 'http:' is not supported"),
            std::string::npos);
}

// The model with a base colour texture whose image has `uri` (the BMP written at `bmp_at`).
void write_textured(const fs::path& model, const std::string& uri, const fs::path& bmp_at) {
  const std::vector<uint8_t> bmp = test::tiny_bmp();
  std::ofstream(bmp_at, std::ios::binary)
      .write(reinterpret_cast<const char*>(bmp.data()), bmp.size());
  GltfFile file = test::make_two_bone_model();
  file.doc["images"] = {{{"uri", uri}}};
  file.doc["textures"] = {{{"source", 0}}};
  file.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  file.doc["meshes"][0]["primitives"][0]["material"] = 0;
  file.write_gltf(model);
}

TEST(GltfUri, ImageUrisFollowTheSameRules) {
  NestedModel m;
  write_textured(m.model, "../outside.bmp", m.folder / "../outside.bmp");
  EXPECT_EQ(load_error(m.model),
            m.model.string() + ": image 0 uri '../outside.bmp': '..' leaves the model's folder " +
                m.canonical_folder());
  fs::create_symlink(m.folder / "../outside.bmp", m.folder / "link.bmp");
  write_textured(m.model, "link.bmp", m.folder / "../outside.bmp");
  EXPECT_NE(load_error(m.model).find("image 0 uri 'link.bmp': leads (through a symbolic link)"),
            std::string::npos);
  write_textured(m.model, "in%20side.bmp", m.folder / "in side.bmp");
  const Character c = load_gltf(m.model);
  ASSERT_EQ(c.textures.size(), 1u);
  EXPECT_EQ(c.textures[0].pixels, (std::vector<uint8_t>{255, 0, 0, 255, 0, 0, 255, 255}));
}

TEST(GltfUri, AModelThatIsNotARegularFileSaysSo) {
  TempDir dir;
  const fs::path fifo = dir / "fifo.gltf";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(load_error(fifo), fifo.string() + ": not a regular file (a FIFO)");
  EXPECT_EQ(load_error("/dev/zero"), "/dev/zero: not a regular file (a character device)");
  EXPECT_EQ(load_error(dir.path()), dir.path().string() + ": not a regular file (a folder)");
  EXPECT_EQ(load_error(dir / "missing.gltf"), (dir / "missing.gltf").string() + ": no such file");
}

TEST(GltfUri, ABufferThatIsNotARegularFileSaysSo) {
  NestedModel m;
  m.write("fifo.bin", "m.bin");
  ASSERT_EQ(::mkfifo((m.folder / "fifo.bin").c_str(), 0600), 0);
  EXPECT_EQ(load_error(m.model),
            m.refused("fifo.bin", m.canonical_folder() + "/fifo.bin: not a regular file (a FIFO)"));
}

// The model with buffer 0's uri replaced by `uri` and its byteLength by `length`.
void write_buffer(const fs::path& path, const std::string& uri, std::size_t length) {
  GltfFile file = test::make_two_bone_model();
  file.write_gltf(path);
  std::ifstream in(path);
  nlohmann::json doc = nlohmann::json::parse(in);
  doc["buffers"][0] = {{"uri", uri}, {"byteLength", length}};
  std::ofstream(path) << doc.dump();
}

TEST(GltfUri, InvalidDataUrisSaySo) {
  TempDir dir;
  const fs::path path = dir / "m.gltf";
  const std::string not_base64 = "data:application/octet-stream,hello";
  write_buffer(path, not_base64, 5);
  EXPECT_EQ(load_error(path), path.string() + ": buffer 0 uri '" + not_base64 +
                                  "': invalid data URI: not base64 (no ';base64' before the ',')");
  const std::string bad_character = "data:application/octet-stream;base64,AAAA@AAA";
  write_buffer(path, bad_character, 6);
  EXPECT_EQ(load_error(path),
            path.string() + ": buffer 0 uri '" + bad_character +
                "': invalid data URI: character '@' at position 4 of the data is not base64");
  const GltfFile model = test::make_two_bone_model();
  const std::string short_uri = "data:application/octet-stream;base64," + test::base64(model.bin);
  write_buffer(path, short_uri, model.bin.size() + 100);
  EXPECT_EQ(load_error(path), path.string() + ": buffer 0 uri '" + short_uri.substr(0, 80) +
                                  "...': the data URI holds " + std::to_string(model.bin.size()) +
                                  " bytes, byteLength says " +
                                  std::to_string(model.bin.size() + 100));
}

}  // namespace
}  // namespace skinray
