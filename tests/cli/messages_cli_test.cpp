// Messages a person understands: a misspelled command, option, joint or animation is refused
// before anything is written, naming it and suggesting what it most likely meant; an output
// name that is a folder or whose extension is not the option's format is refused before any
// work.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "skinning/name_match.h"
#include "tests/cli/cli_runner.h"
#include "tests/scenes/gltf_model.h"

namespace skinray::test {
namespace {

TEST(MessagesCli, AMisspelledCommandOrOptionSuggestsTheClosest) {
  const auto folder = fresh_test_folder();
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"compar", "unknown command 'compar'; did you mean compare?"},
      {"rendr --scene arm", "unknown command 'rendr'; did you mean render?"},
      {"frobnicate", "unknown command 'frobnicate' (the commands: info, stats, pose, render"},
      {"compare --foucs none", "compare: unknown option --foucs; did you mean --focus?"},
      {"stats --jsn", "stats: unknown option --jsn; did you mean --json?"},
      {"report --turntable-frams=3", "did you mean --turntable-frames?"},
      {"compare --zzzzzz", "compare: unknown option --zzzzzz (see skinray compare --help)"},
  };
  for (const auto& c : cases) {
    const CliRun run = run_skinray(c.arguments + " -o " + (folder / "x.png").string());
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.all();
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.arguments << "\n" << run.err;
  }
  EXPECT_EQ(files_in(folder), std::vector<std::string>{}) << "nothing written";
  // Known names, values that look like options after "--", and short options pass.
  EXPECT_EQ(run_skinray("stats --scene arm --resolution=16 --json").exit_code, 0);
  EXPECT_EQ(run_skinray("--help").exit_code, 0);
}

TEST(MessagesCli, ClosestNameIsWithinAThirdOfTheWord) {
  const std::vector<std::string> names = {"focus", "facing", "format", "json"};
  EXPECT_EQ(closest_name("foucs", names), "focus");  // a swap is one edit
  EXPECT_EQ(closest_name("focsu", names), "focus");
  EXPECT_EQ(closest_name("jsn", names), "json");  // 3 letters: one edit allowed
  EXPECT_EQ(closest_name("xyz", names), "");
  EXPECT_EQ(closest_name("facin", names), "facing");
  EXPECT_EQ(closest_name("", names), "");
}

// The loader tests' two-bone quad, given normals (so that its joints own smooth vertices a
// close-up can focus on), Mixamo's joint names and an animation "Walk" bending the second joint.
std::filesystem::path write_mixamo_model(const std::filesystem::path& folder) {
  GltfFile file = make_two_bone_model();
  file.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] =
      file.add_data(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3");
  file.doc["nodes"][1]["name"] = "mixamorig:LeftArm";
  file.doc["nodes"][2]["name"] = "mixamorig:LeftForeArm";
  const double s = std::sqrt(0.5);
  const int times = file.add_data(std::vector<float>{0, 1}, kFloat, "SCALAR");
  const int rotations =
      file.add_data(std::vector<float>{0, 0, 0, 1, 0, 0, float(s), float(s)}, kFloat, "VEC4");
  file.doc["animations"] = {
      {{"name", "Walk"},
       {"samplers", {{{"input", times}, {"output", rotations}}}},
       {"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}}}}};
  const std::filesystem::path path = folder / "mixamo.gltf";
  file.write_gltf(path);
  return path;
}

TEST(MessagesCli, AJointOrAnimationMatchingWithoutCaseOrPrefixIsSuggested) {
  const auto folder = fresh_test_folder();
  const std::filesystem::path model = write_mixamo_model(folder);
  const auto out = folder / "out";
  std::filesystem::create_directories(out);
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"compare " + model.string() + " --size 64x48 --spp 1 --focus LeftArm -o " +
           (out / "c.png").string(),
       "--focus: mixamo: no joint 'LeftArm'; did you mean 'mixamorig:LeftArm'?"},
      {"compare " + model.string() + " --size 64x48 --spp 1 --focus leftforearm -o " +
           (out / "c.png").string(),
       "no joint 'leftforearm'; did you mean 'mixamorig:LeftForeArm'?"},
      {"compare " + model.string() + " --size 64x48 --spp 1 --focus Knee -o " +
           (out / "c.png").string(),
       "no joint 'Knee'; the joints are: mixamorig:LeftArm, mixamorig:LeftForeArm"},
      {"pose " + model.string() + " --anim walk --method exact --out " + (out / "p.ply").string(),
       "no animation 'walk'; did you mean 'Walk'?"},
      {"stats " + model.string() + " --anim Armature|Walk", "did you mean 'Walk'?"},
      {"render " + model.string() + " --anim Run --size 64x48 -o " + (out / "r.png").string(),
       "no animation 'Run'; the animations are: 0 'Walk'"},
  };
  for (const auto& c : cases) {
    const CliRun run = run_skinray(c.arguments);
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.all();
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.arguments << "\n" << run.err;
  }
  EXPECT_EQ(files_in(out), std::vector<std::string>{}) << "nothing written";
  // The names themselves are taken.
  EXPECT_EQ(run_skinray("pose " + model.string() + " --anim Walk --method exact --out " +
                        (out / "p.ply").string())
                .exit_code,
            0);
}

TEST(MessagesCli, NameMatchingRules) {
  const std::vector<std::string> joints = {"mixamorig:LeftArm", "mixamorig:RightArm",
                                           "mixamorig_LeftHand", "Armature|Spine", "Hips"};
  const auto matched = [&](const std::string& given) {
    const NameMatch match = match_name(given, joints);
    std::vector<std::string> names;
    for (std::size_t i : match.names) names.push_back(joints[i]);
    return names;
  };
  EXPECT_TRUE(match_name("Hips", joints).exact);
  EXPECT_FALSE(match_name("hips", joints).exact);
  EXPECT_EQ(matched("hips"), std::vector<std::string>{"Hips"});
  EXPECT_EQ(matched("LeftArm"), std::vector<std::string>{"mixamorig:LeftArm"});
  EXPECT_EQ(matched("lefthand"), std::vector<std::string>{"mixamorig_LeftHand"});
  EXPECT_EQ(matched("Spine"), std::vector<std::string>{"Armature|Spine"});
  EXPECT_EQ(matched("mixamorig:Hips"), std::vector<std::string>{"Hips"});  // a prefix given
  EXPECT_EQ(matched("Armature|LeftArm"), std::vector<std::string>{"mixamorig:LeftArm"});
  EXPECT_EQ(matched("LeftAmr"), std::vector<std::string>{"mixamorig:LeftArm"});  // a swap
  EXPECT_EQ(matched("ightArm"), std::vector<std::string>{"mixamorig:RightArm"});
  EXPECT_EQ(matched("Arm"), std::vector<std::string>{});
  EXPECT_EQ(matched("eftArm"), (std::vector<std::string>{"mixamorig:LeftArm"}));
  EXPECT_EQ(matched("xxxxArm"), std::vector<std::string>{}) << "4 edits: more than a third";
  EXPECT_EQ(matched("mixamorig:Arm"), std::vector<std::string>{});
  EXPECT_EQ(matched("ghtArm"), std::vector<std::string>{"mixamorig:RightArm"});
  // Several by one rule: all of them.
  EXPECT_EQ(match_name("Arm", std::vector<std::string>{"Left_Arm", "Right_Arm"}).names,
            (std::vector<std::size_t>{0, 1}));
  const std::vector<std::string> two = {"Left_Arm", "Right_Arm"};
  const NameMatch both = match_name("arm", two);
  EXPECT_EQ(unmatched_name_message("joint", "arm", two, both, ""),
            "no joint 'arm'; did you mean 'Left_Arm' or 'Right_Arm'?");
  // No match among many: the first 10 and how many more, and where to see them all.
  std::vector<std::string> many;
  for (int i = 0; i < 67; ++i) many.push_back("bone" + std::to_string(i));
  const NameMatch none = match_name("zzzzzzzz", many);
  EXPECT_TRUE(none.names.empty());
  EXPECT_EQ(unmatched_name_message("joint", "zzzzzzzz", many, none, "HINT"),
            "no joint 'zzzzzzzz'; the joints are: bone0, bone1, bone2, bone3, bone4, bone5, "
            "bone6, bone7, bone8, bone9 and 57 more (HINT)");
}

TEST(MessagesCli, AnOutputThatIsAFolderOrOfAnotherFormatIsRefusedBeforeAnyWork) {
  const auto folder = fresh_test_folder();
  const std::string dir = (folder / "out").string();
  std::filesystem::create_directories(dir);
  std::ofstream(folder / "spec.json") << "{}";
  const std::string small = "--scene arm --resolution 16 --size 64x48 --spp 1 ";
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"compare " + small + "-o " + dir,
       "-o " + dir + ": is a folder; give a file name such as " + dir + "/compare.png"},
      {"compare " + small + "-o " + dir + "/",
       "-o " + dir + "/: is a folder; give a file name such as " + dir + "/compare.png"},
      {"render " + small + "-o " + dir + "/x.gif",
       "-o " + dir +
           "/x.gif: -o writes an image, so its name ends in .png, .exr, .tif or .jpg "
           "(not .gif)"},
      {"turntable " + small + "--frames 2 --gif " + dir + "/x.png -o " + dir + "/frames",
       "--gif " + dir + "/x.png: --gif writes a GIF, so its name ends in .gif (not .png)"},
      {"turntable " + small + "--frames 2 --mp4 " + dir + "/x.gif -o " + dir + "/frames",
       "--mp4 " + dir + "/x.gif: --mp4 writes an MP4 video, so its name ends in .mp4 (not .gif)"},
      {"pose --scene arm --method exact -o " + dir + "/x.png",
       "--out " + dir + "/x.png: --out writes a mesh, so its name ends in .ply or .obj (not .png)"},
      {"pose --scene arm --method exact --out " + dir,
       "--out " + dir + ": is a folder; give a file name such as " + dir + "/pose.ply"},
      {"stats --scene arm --plot " + dir + "/x.gif",
       "--plot " + dir + "/x.gif: --plot writes a chart, so its name ends in .svg or .png"},
      {"check " + (folder / "spec.json").string() + " --junit " + dir + "/x.json",
       "--junit " + dir + "/x.json: --junit writes a JUnit XML report, so its name ends in .xml"},
      {"render " + small + "-o " + dir + "/noextension",
       "so its name ends in .png, .exr, .tif or .jpg (it has no extension)"},
  };
  for (const auto& c : cases) {
    const CliRun run = run_skinray(c.arguments);
    EXPECT_EQ(run.exit_code, 2) << c.arguments << "\n" << run.all();
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.arguments << "\n" << run.err;
  }
  EXPECT_EQ(files_in(dir), std::vector<std::string>{}) << "nothing written, no frame folder";
  EXPECT_EQ(files_in(folder), (std::vector<std::string>{"out", "spec.json"}));
  // Any case of a known extension passes the check.
  EXPECT_EQ(
      run_skinray("pose --scene arm --resolution 16 --method exact --out " + dir + "/posed.PLY")
          .exit_code,
      0);
}

}  // namespace
}  // namespace skinray::test
