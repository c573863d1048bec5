// OpenImageIO is loaded (as the image module, renderer/images/image_library.h) only by commands
// that read or write images: the dynamic loader's own log (LD_DEBUG=files) says which shared
// libraries each command opened.
#include <string>

#include <gtest/gtest.h>

#include "tests/cli/cli_runner.h"

namespace skinray {
namespace {

struct Loaded {
  int exit_code = -1;
  bool openimageio = false, module = false;
};

Loaded libraries_of(const std::string& arguments) {
  test::CliOptions options;
  options.environment = {"LD_DEBUG=files"};
  const test::CliRun run = test::run_skinray(arguments, options);
  return {run.exit_code, run.err.find("libOpenImageIO.so") != std::string::npos,
          run.err.find("libskinray_images.so") != std::string::npos};
}

TEST(ImageModule, CommandsWithoutImagesNeverLoadOpenImageIO) {
  const std::string folder = test::fresh_test_folder().string();
  const std::string arm = " --scene arm --resolution 16";
  for (const std::string& command :
       {std::string("--help"), std::string("--version"), "info" + arm, "stats" + arm,
        "stats --json" + arm, "pose" + arm + " --method exact --out " + folder + "/posed.ply"}) {
    const Loaded loaded = libraries_of(command);
    EXPECT_EQ(loaded.exit_code, 0) << command;
    EXPECT_FALSE(loaded.openimageio) << command << " loaded OpenImageIO";
    EXPECT_FALSE(loaded.module) << command << " loaded the image module";
  }
}

TEST(ImageModule, CommandsWithImagesLoadItAsTheModule) {
  const std::string folder = test::fresh_test_folder().string();
  const std::string arm = " --scene arm --resolution 16 --size 80x60 --spp 1";
  for (const std::string& command : {"render" + arm + " -o " + folder + "/r.png",
                                     "compare" + arm + " --focus none -o " + folder + "/c.png"}) {
    const Loaded loaded = libraries_of(command);
    EXPECT_EQ(loaded.exit_code, 0) << command;
    EXPECT_TRUE(loaded.module) << command;
    EXPECT_TRUE(loaded.openimageio) << command;
  }
}

// --version names the build and what it runs with, without loading the image module: the
// OpenImageIO it was built with, Embree's version and the kernels this CPU takes.
TEST(ImageModule, VersionNamesTheBuildAndItsLibraries) {
  const test::CliRun run = test::run_skinray("--version");
  EXPECT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(run.out.rfind("skinray 0.1.0 (git ", 0), 0u) << run.out;
  EXPECT_NE(run.out.find("built with OpenImageIO 2.4"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("(Embree 3.13"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("kernels: skinning "), std::string::npos) << run.out;
}

}  // namespace
}  // namespace skinray
