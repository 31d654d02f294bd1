// The commands over tiled maps streamed through the tile cache: `occ render --memory` gives the
// same bytes for every budget that holds the view's working set (which --report prints) and
// below it fails naming the budget needed; a truncated map fails with one line naming the file
// and writes nothing; `occ play --stream N` gives the same snapshots run after run.
#include "engine/maps/map_file.hpp"
#include "tests/occ_command.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

using occ::test::runOcc;
namespace fs = std::filesystem;

namespace {

const std::string kDir = std::string(OCC_TEST_TMP) + "/stream_cli";

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A 2048-wide cross map of the house's hall, made once.
const std::string& hallMap() {
  static const std::string path = [] {
    fs::create_directories(kDir);
    const auto r =
        runOcc("synth '" + std::string(OCC_SOURCE_DIR) + "/tours/house/scene.yaml' '" + kDir +
                   "/maps' --width 2048 --viewpoint hall --viewpoint study --ss 1",
               kDir + "/synth");
    EXPECT_EQ(r.status, 0) << r.err;
    return kDir + "/maps/hall.exr";
  }();
  return path;
}

double jsonNumber(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("\"" + key + "\": ([0-9.eE+-]+)"))) return -1;
  return std::stod(m[1]);
}

}  // namespace

TEST(StreamCli, RenderIsTheSameForEveryBudgetThatHoldsTheWorkingSet) {
  const std::string map = hallMap(), view = " --size 1280x800 --yaw 30 --pitch 10 --fov 70";
  const auto a = runOcc(
      "render '" + map + "' '" + kDir + "/m64.png'" + view + " --memory 64 --report --frames 1",
      kDir + "/r64");
  const auto b = runOcc(
      "render '" + map + "' '" + kDir + "/m4096.png'" + view + " --memory 4096 --report --frames 1",
      kDir + "/r4096");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  const std::string ia = slurp(kDir + "/m64.png"), ib = slurp(kDir + "/m4096.png");
  ASSERT_FALSE(ia.empty());
  EXPECT_TRUE(ia == ib) << "the 64 MiB and 4096 MiB renders differ";
  const double ws = jsonNumber(a.out, "working_set_mib"),
               tiles = jsonNumber(a.out, "working_set_tiles");
  EXPECT_GT(tiles, 10) << a.out;
  EXPECT_LT(ws, 64) << a.out;
  EXPECT_GT(jsonNumber(a.out, "tiles_read"), tiles - 1) << a.out;
  EXPECT_GE(jsonNumber(a.out, "wait_ms"), 0) << a.out;
  EXPECT_EQ(jsonNumber(a.out, "working_set_tiles"), jsonNumber(b.out, "working_set_tiles"));

  // Below the working set (2.8 MiB: occ render reads no coarse level this view does not
  // sample): exit 1, one line naming the map and the budget it needs, no image.
  ASSERT_GT(ws, 2) << a.out;
  fs::remove(kDir + "/m6.exr");
  const auto c =
      runOcc("render '" + map + "' '" + kDir + "/m6.exr'" + view + " --memory 2", kDir + "/r6");
  EXPECT_EQ(c.status, 1) << c.err;
  EXPECT_NE(c.err.find(map), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("--memory "), std::string::npos) << c.err;
  EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
  EXPECT_FALSE(fs::exists(kDir + "/m6.exr"));
}

TEST(StreamCli, ATruncatedTiledMapFailsNamingTheFileAndWritesNothing) {
  const std::string map = hallMap(), cut = kDir + "/cut.exr";
  const std::string bytes = slurp(map);
  {
    std::ofstream o(cut, std::ios::binary);
    o.write(bytes.data(), std::streamsize(bytes.size() * 2 / 3));
  }
  const auto r =
      runOcc("render '" + cut + "' '" + kDir + "/cut.png' --size 320x200", kDir + "/cut");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find(cut), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(kDir + "/cut.png"));
}

TEST(StreamCli, PlayStreamSharpensAfterATransitionTheSameWayEveryRun) {
  hallMap();
  {
    std::ofstream t(kDir + "/tour.yaml");
    t << "occ_tour: 1\nnodes:\n"
         "  - {id: hall, map: maps/hall.exr, hotspots: [{id: to-study, target: study, yaw: 40, "
         "pitch: 0}]}\n"
         "  - {id: study, map: maps/study.exr, view: {fov: 70}}\n";
    std::ofstream s(kDir + "/walk.yaml");
    s << "occ_script: 1\ntour: tour.yaml\nsize: [320, 200]\nfps: 30\nquality: balanced\n"
         "steps:\n  - snapshot: s0.png\n  - follow: to-study\n  - wait: 0.7\n";
    for (int k = 1; k <= 12; ++k) s << "  - snapshot: s" << k << ".png\n";
  }
  auto play = [&](const std::string& name, const std::string& opts) {
    const auto r = runOcc("play '" + kDir + "/walk.yaml' --out '" + kDir + "/" + name + "' " + opts,
                          kDir + "/" + name + "-log");
    EXPECT_EQ(r.status, 0) << r.err;
    std::vector<std::string> shots;
    for (int k = 0; k <= 12; ++k)
      shots.push_back(slurp(kDir + "/" + name + "/s" + std::to_string(k) + ".png"));
    return std::make_pair(shots, r.out);
  };
  const auto [ref, refOut] = play("wait", "");
  const auto [a, aOut] = play("stream-a", "--stream 16");
  const auto [b, bOut] = play("stream-b", "--stream 16");
  for (int k = 0; k <= 12; ++k) {
    ASSERT_FALSE(a[std::size_t(k)].empty()) << k;
    EXPECT_TRUE(a[std::size_t(k)] == b[std::size_t(k)]) << "s" << k << " differs between runs";
  }
  // Drawn coarser on arrival, and sharp (the waiting run's frame) a few frames later.
  EXPECT_FALSE(a[1] == ref[1]) << "the first frame at the study was already sharp";
  EXPECT_TRUE(a[12] == ref[12]) << "still not sharp after 12 frames of 16 tiles";
  int firstSharp = -1;
  for (int k = 1; k <= 12 && firstSharp < 0; ++k)
    if (a[std::size_t(k)] == ref[std::size_t(k)]) firstSharp = k;
  for (int k = firstSharp; k <= 12; ++k) EXPECT_TRUE(a[std::size_t(k)] == ref[std::size_t(k)]) << k;
  // Both report the tiles they read; only the waiting run waits.
  EXPECT_NE(refOut.find("tiles read"), std::string::npos) << refOut;
  EXPECT_NE(aOut.find(", 0.000 s waiting for tiles"), std::string::npos) << aOut;
}
