// `occ synth` end to end: the maps it writes are the engine's renderViewpoint, bit for bit (float
// maps), with the self-describing attributes; problems give exit 1 with FILE:LINE:COLUMN lines,
// usage errors exit 2. Fails when the occ binary has not been built (tests/occ_command.hpp).
#include "engine/maps/map_file.hpp"
#include "engine/scene/scene.hpp"
#include "tests/occ_command.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

// One folder per test: CTest runs the tests of this file in parallel processes.
std::string testDir() {
  return std::string(OCC_TEST_TMP) + "/synth_cli/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

// A small scene whose maps are float (a sun of 1e5 large enough for coarse texel centres).
constexpr const char* kScene = R"(
sky: {sun: {yaw: 0, pitch: 5, diameter: 30, radiance: 100000}}
materials:
  chk: {texture: checker, color: 0.8, color2: 0.2, size: 0.4}
rooms:
  - id: room
    min: [0, 0, 0]
    max: [4, 3, 4]
    walls: chk
    openings:
      - {wall: north, type: window, center: 2, width: 3, sill: 0.2, height: 2.6}
viewpoints:
  - {name: a, position: [2, 1.6, 2]}
  - {name: b, position: [1, 1.2, 3]}
)";

using Result = occ::test::OccResult;

Result occ(const std::string& args) { return occ::test::runOcc(args, testDir()); }

class SynthCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(OCC_BINARY)) << "the occ binary is missing: " << OCC_BINARY;
    fs::remove_all(testDir());
    fs::create_directories(testDir());
    std::ofstream(testDir() + "/scene.yaml") << kScene;
  }
};

TEST_F(SynthCli, WritesEveryViewpointAsTheEngineRendersIt) {
  const Result r = occ("synth '" + testDir() + "/scene.yaml' '" + testDir() + "/maps' --width 48 --ss 4 --layout octahedral");
  ASSERT_EQ(r.status, 0) << r.err;
  const occ::Scene scene = occ::loadScene(testDir() + "/scene.yaml");
  const occ::Layout layout = occ::Layout::fromWidth(occ::LayoutKind::Octahedral, 48,
                                                    occ::defaultGuard(occ::LayoutKind::Octahedral));
  for (const char* name : {"a", "b"}) {
    const std::string path = testDir() + "/maps/" + name + ".exr";
    ASSERT_TRUE(fs::exists(path)) << path;
    const occ::EnvMap got = occ::readMap(path);
    const occ::EnvMap want = occ::renderViewpoint(scene, *occ::findViewpoint(scene, name), layout, 4);
    EXPECT_TRUE(got.layout == want.layout) << name;
    EXPECT_EQ(got.meta.pixelType, occ::PixelType::Float) << name;
    EXPECT_EQ(got.meta.source, testDir() + "/scene.yaml#" + name);
    EXPECT_EQ(got.meta.createdBy, "occ synth");
    EXPECT_EQ(got.rgb, want.rgb) << name;
  }
  EXPECT_NE(r.out.find("a "), std::string::npos) << r.out;
}

TEST_F(SynthCli, OneViewpointOnly) {
  // Each occ start costs about a second on a loaded machine: few invocations, each checking much.
  const Result r = occ("synth '" + testDir() + "/scene.yaml' --viewpoint b '" + testDir() + "/one' --width 32 --ss 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(testDir() + "/one/b.exr"));
  EXPECT_FALSE(fs::exists(testDir() + "/one/a.exr"));
  EXPECT_NE(r.out.find("1 viewpoint, cross 40x36"), std::string::npos) << r.out;
}

TEST_F(SynthCli, SceneProblemsExitOneWithPositions) {
  std::ofstream(testDir() + "/bad.yaml") << "rooms:\n  - id: r\n    mni: [0, 0, 0]\n";
  const Result r = occ("synth '" + testDir() + "/bad.yaml' '" + testDir() + "/x'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(testDir() +
                       "/bad.yaml:3:5: error: unknown key 'mni' in room 'r' (did you mean 'min'?)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("occ synth: " + testDir() + "/bad.yaml: 3 problems in the scene file"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(testDir() + "/x"));
}

TEST_F(SynthCli, UnknownViewpointExitsOneAndUsageErrorsExitTwo) {
  Result r = occ("synth '" + testDir() + "/scene.yaml' '" + testDir() + "/m' --viewpoint c --width 32");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("no viewpoint 'c' (known: a, b)"), std::string::npos) << r.err;
  r = occ("synth '" + testDir() + "/scene.yaml' '" + testDir() + "/m' --ss 3");
  EXPECT_EQ(r.status, 2) << r.err;
  r = occ("synth '" + testDir() + "/scene.yaml'");
  EXPECT_EQ(r.status, 2) << r.err;
}

}  // namespace
