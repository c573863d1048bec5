// Broken files: each is an InputError naming the file and what is wrong, never a crash.
#include <gtest/gtest.h>

#include "scenes/gltf_loader.h"
#include "tests/scenes/bad_inputs.h"

namespace skinray {
namespace {

class BadInputTest : public ::testing::TestWithParam<test::BadInput> {};

TEST_P(BadInputTest, IsAnInputErrorNamingFileAndProblem) {
  const test::BadInput& bad = GetParam();
  test::TempDir dir;
  const std::filesystem::path path = dir / bad.file;
  bad.write(path);
  try {
    load_gltf(path);
    FAIL() << bad.name << ": loaded without error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(bad.problem), std::string::npos)
        << "expected '" << bad.problem << "' in: " << message;
  }
}

INSTANTIATE_TEST_SUITE_P(Loader, BadInputTest, ::testing::ValuesIn(test::bad_inputs()),
                         [](const auto& info) { return info.param.name; });

TEST(BadInput, MissingFileIsAnInputError) {
  EXPECT_THROW(load_gltf("/nonexistent/skinray/model.gltf"), InputError);
}

}  // namespace
}  // namespace skinray
