// `occ build` end to end: what it prints and its exit status, a second run converting nothing,
// --force, --dry-run, --check, a photo that cannot be read, and --jobs run by GNU parallel.
#include "tests/tour/photos.hpp"

#include <gtest/gtest.h>

namespace occ {
namespace {

namespace fs = std::filesystem;

const char* kTour = R"(occ_tour: 1
defaults:
  convert: {width: 96}
nodes:
  - id: a
    panorama: photos/a.exr
    hotspots: [{id: to-b, target: b, yaw: 0, pitch: 0}]
  - id: b
    panorama: photos/b.exr
    hotspots: [{id: to-c, target: c, yaw: 0, pitch: 0}]
  - id: c
    panorama:
      cube: [cube/f.exr, cube/r.exr, cube/b.exr, cube/l.exr, cube/u.exr, cube/d.exr]
    hotspots: [{id: to-a, target: a, yaw: 0, pitch: 0}]
)";

fs::path setUp() {
  const fs::path dir = test::scratchDir("build_cli");
  test::writeEquirect((dir / "photos/a.exr").string(), 64, test::codedScene);
  test::writeEquirect((dir / "photos/b.exr").string(), 64, test::codedScene);
  const char* faces[] = {"f", "r", "b", "l", "u", "d"};
  for (int f = 0; f < 6; ++f)
    test::writeImageOf((dir / "cube" / (std::string(faces[f]) + ".exr")).string(), 16, 16,
                       test::codedScene, [](double, double) { return Vec3d(0, 0, -1); });
  test::writeText(dir / "tour.yaml", kTour);
  return dir;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(BuildCli, BuildsWhatIsStaleAndASecondRunNothing) {
  const fs::path dir = setUp();
  test::Run r = test::runOcc(dir, "build --dry-run tour.yaml");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out,
            "would convert a: not built yet\nwould convert b: not built yet\nwould convert c: not "
            "built yet\n"
            "3 to convert, 0 up to date\n");
  EXPECT_FALSE(fs::exists(dir / ".occ-cache"));
  r = test::runOcc(dir, "build tour.yaml --check");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(test::lastLine(r.out), "3 stale, 0 up to date");

  r = test::runOcc(dir, "build tour.yaml");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(has(r.out, "converted a -> .occ-cache/tour/a.exr: cross, 104 x 78 texels, half"))
      << r.out;
  EXPECT_TRUE(has(r.out, "converted c -> .occ-cache/tour/c.exr: cross")) << r.out;
  EXPECT_EQ(test::lastLine(r.out), "3 converted, 0 up to date");
  for (const char* n : {"a", "b", "c"})
    EXPECT_TRUE(fs::exists(dir / ".occ-cache/tour" / (std::string(n) + ".exr")));

  r = test::runOcc(dir, "build tour.yaml");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "0 converted, 3 up to date\n");
  r = test::runOcc(dir, "build tour.yaml --check");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "0 stale, 3 up to date\n");
  r = test::runOcc(dir, "build tour.yaml --force --node b");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(test::lastLine(r.out), "1 converted, 0 up to date");
  r = test::runOcc(dir, "lint tour.yaml");
  EXPECT_EQ(r.status, 0) << r.out;
}

TEST(BuildCli, APhotoThatCannotBeReadIsNamedTheOthersConvertAndNoPartialMapIsLeft) {
  const fs::path dir = setUp();
  test::writeText(dir / "photos/b.exr", "this is not an image");
  const test::Run r = test::runOcc(dir, "build tour.yaml");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.err, "occ build: node 'b': ")) << r.err;
  EXPECT_TRUE(has(r.err, "photos/b.exr")) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(test::lastLine(r.out), "2 converted, 0 up to date, 1 failed");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir / ".occ-cache/tour"))
    left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"a.exr", "c.exr"}));
  // lint says what is missing and what to do.
  const test::Run lint = test::runOcc(dir, "lint tour.yaml");
  EXPECT_EQ(lint.status, 1);
  EXPECT_TRUE(has(lint.out, "error: node 'b': map not built yet")) << lint.out;
  EXPECT_TRUE(has(lint.out, "run 'occ build tour.yaml'")) << lint.out;
}

TEST(BuildCli, RenderPlayAndViewNameAStaleMapAndSayToRunOccBuild) {
  const fs::path dir = setUp();
  ASSERT_EQ(test::runOcc(dir, "build tour.yaml").status, 0);
  test::writeEquirect((dir / "photos/b.exr").string(), 64,
                      [](const Vec3d& d) { return 0.5 * test::codedScene(d); });
  const std::string stale =
      "tour.yaml:9:15: warning: node 'b': map .occ-cache/tour/b.exr is out of date (photo "
      "photos/b.exr changed since the map was built); run 'occ build tour.yaml'\n";
  test::Run r = test::runOcc(dir, "render tour.yaml b.png --node b --size 32x16");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, stale);
  r = test::runOcc(
      dir, "render tour.yaml a.png --node a --size 32x16");  // another node: not its business
  EXPECT_EQ(r.err, "");
  test::writeText(
      dir / "walk.yaml",
      "occ_script: 1\ntour: tour.yaml\nsize: [32, 16]\nsteps:\n  - expect: {node: a}\n");
  r = test::runOcc(dir, "play walk.yaml --quiet");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, stale);
  r = test::runOcc(dir, "view tour.yaml --frames 1 </dev/null");
  EXPECT_EQ(r.err.rfind(stale, 0), 0u) << r.err;  // then the window (or no display)
  // A map never built: an error for all of them, naming the node.
  fs::remove(dir / ".occ-cache/tour/c.exr");
  const std::string missing = "node 'c': map not built yet (looked for " +
                              (dir / ".occ-cache/tour/c.exr").string() +
                              "); run 'occ build tour.yaml'";
  for (const char* cmd : {"render tour.yaml c.png --node c --size 32x16", "play walk.yaml",
                          "view tour.yaml --frames 1"}) {
    r = test::runOcc(dir, cmd);
    EXPECT_EQ(r.status, 1) << cmd;
    EXPECT_NE(r.err.find(missing), std::string::npos) << cmd << ": " << r.err;
  }
}

TEST(BuildCli, UsageErrorsExitTwo) {
  const fs::path dir = setUp();
  test::Run r = test::runOcc(dir, "build tour.yaml --node bb");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "occ build: --node bb: tour.yaml has no such node (did you mean 'b'?)\n");
  r = test::runOcc(dir, "build tour.yaml --check --dry-run");
  EXPECT_EQ(r.status, 2);
  r = test::runOcc(dir, "build");
  EXPECT_EQ(r.status, 2);
  test::writeText(dir / "bad.yaml", "occ_tour: 1\nnodes:\n  - {id: x, panorama: {cube: [a, b]}}\n");
  r = test::runOcc(dir, "build bad.yaml");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(has(r.err, "bad.yaml:3:30: error: nodes[0].panorama.cube: expected the six faces"))
      << r.err;
}

TEST(BuildCli, AJobFileRunThroughGnuParallelLeavesNothingStale) {
  if (std::system("parallel --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "GNU parallel is not installed (tools/setup.sh installs it)";
  const fs::path dir = setUp();
  test::Run r = test::runOcc(dir, "build tour.yaml --node a");  // one already built
  ASSERT_EQ(r.status, 0) << r.err;
  r = test::runOcc(dir, "build tour.yaml --jobs jobs.txt");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "wrote jobs.txt: 2 jobs, 1 up to date\n");
  const std::string jobs = test::readText(dir / "jobs.txt");
  const std::string self = fs::canonical(OCC_BINARY).string();
  EXPECT_EQ(jobs, "'" + self + "' build '" + (dir / "tour.yaml").string() + "' --node 'b'\n'" +
                      self + "' build '" + (dir / "tour.yaml").string() + "' --node 'c'\n");
  EXPECT_FALSE(fs::exists(dir / ".occ-cache/tour/b.exr"));  // --jobs converts nothing
  // From another folder, as a remote shell would start them.
  const std::string cmd =
      "cd / && parallel --will-cite -j 2 < '" + (dir / "jobs.txt").string() + "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  r = test::runOcc(dir, "build tour.yaml --check");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, "0 stale, 3 up to date\n");
  r = test::runOcc(dir, "build tour.yaml --jobs jobs.txt");
  EXPECT_EQ(r.out, "wrote jobs.txt: 0 jobs, 3 up to date\n");
  EXPECT_EQ(test::readText(dir / "jobs.txt"), "");
}

}  // namespace
}  // namespace occ
