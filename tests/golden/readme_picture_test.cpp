// The README's picture is what the quickstart writes. `.ci/quickstart` renders the built-in
// comparison still with `skinray compare -o out/compare.png`; this test runs that command, shrinks
// the still to kWidth pixels wide (OpenImageIO's resize) and compares it with
// tests/golden/readme/compare.png under the golden tolerance. SKINRAY_UPDATE_GOLDENS=1 rewrites
// the picture (tests/golden/README.md).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "tests/golden/golden_compare.h"

namespace skinray::golden {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 1024;
const fs::path kPicture = fs::path(SKINRAY_SOURCE_DIR) / "tests" / "golden" / "readme" / "compare.png";
const char* const kQuickstartCommand = "build/renderer/cli/skinray compare -o out/compare.png";

TEST(ReadmePicture, IsTheQuickstartsStillShrunk) {
  std::ifstream in(fs::path(SKINRAY_SOURCE_DIR) / ".ci" / "quickstart");
  std::stringstream quickstart;
  quickstart << in.rdbuf();
  ASSERT_NE(quickstart.str().find(std::string(kQuickstartCommand) + "\n"), std::string::npos)
      << ".ci/quickstart no longer runs '" << kQuickstartCommand << "': change this test with it";

  const fs::path folder = fs::path(SKINRAY_BINARY_DIR) / "tests" / "golden" / "output" / "readme";
  fs::remove_all(folder);
  fs::create_directories(folder / "out");
  const std::string command = "cd '" + folder.string() + "' && '" + SKINRAY_BINARY_DIR +
                              "/renderer/cli/skinray' compare -o out/compare.png > log.txt 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << "see " << (folder / "log.txt");

  const OIIO::ImageBuf still((folder / "out" / "compare.png").string());
  const OIIO::ROI full = still.roi();
  ASSERT_GT(full.width(), kWidth);
  const int height = int(double(full.height()) * kWidth / full.width() + 0.5);
  const OIIO::ImageBuf shrunk =
      OIIO::ImageBufAlgo::resize(still, "", 0.0f, OIIO::ROI(0, kWidth, 0, height, 0, 1, 0, 3));
  const fs::path render = folder / "compare_shrunk.png";
  ASSERT_TRUE(shrunk.write(render.string(), OIIO::TypeDesc::UINT8)) << shrunk.geterror();
  if (updating_goldens()) {
    fs::create_directories(kPicture.parent_path());
    fs::copy_file(render, kPicture, fs::copy_options::overwrite_existing);
    std::printf("updated %s\n", kPicture.c_str());
    return;
  }
  const GoldenResult result = compare_png(render, kPicture, folder / "compare_shrunk.diff.png");
  EXPECT_TRUE(result.passed) << result.message
                             << "; if the change is intended, regenerate (tests/golden/README.md)";
}

}  // namespace
}  // namespace skinray::golden
