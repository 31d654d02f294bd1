// The ray caster through a tile cache: a streamed map draws exactly what the same map drawn
// whole draws, falls back to coarser levels exactly, and renders deterministically.
#include "engine/maps/levels.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/streamed_render.hpp"
#include "tests/maps/tile_test_util.hpp"
#include "tests/render/stream_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace occ {
namespace {

using testing::firstDifference;
using testing::noiseMap;
using testing::samePixel;
using testing::TestTileSource;

RenderOptions options(Sampling s, bool mipmap = false) {
  RenderOptions o;
  o.sampling = s;
  o.mipmap = mipmap;
  return o;
}

Frame flatFrame(const RenderMap& m, const Camera& c, const RenderOptions& o, int w, int h) {
  Frame f;
  renderFrame(m, c, o, w, h, f);
  return f;
}

Frame waitedFrame(const StreamedMap& m, const Camera& c, const RenderOptions& o, int w, int h,
                  WaitedFrame* report = nullptr) {
  Frame f;
  f.width = w, f.height = h;
  TileUse use;
  const WaitedFrame r = renderFrameWaiting(m, c, o, f, use);
  if (report) *report = r;
  return f;
}

// Views across every layout's seams (those of Render.NoSeamInAnyLayout) and a wide one.
const Camera kSeamViews[] = {{0, 45, 40}, {90, 0, 40},  {180, -45, 40},
                             {45, 0, 40}, {180, 0, 40}, {-30, -70, 150}};

TEST(StreamedMap, DrawsWhatTheFlatMapDrawsAcrossTileEdgesSeamsAndLevels) {
  for (LayoutKind kind : kAllLayouts) {
    const EnvMap m = noiseMap(kind, kTwoPi / 1024);
    const auto flat = RenderMap::prepare(m);
    for (int tile : {16, 64}) {
      TileCache cache(256 << 20, tile, 2);
      auto map = cache.open(memoryTileSource(m, tile));
      ASSERT_EQ(map->levelCount(), int(flat->levels().size()));
      for (const Camera& c : kSeamViews)
        for (Sampling s :
             {Sampling::Point, Sampling::U, Sampling::V, Sampling::Bilinear, Sampling::Bicubic})
          for (bool mip : {false, true}) {
            const RenderOptions o = options(s, mip);
            const std::string d =
                firstDifference(flatFrame(*flat, c, o, 120, 80), waitedFrame(*map, c, o, 120, 80));
            EXPECT_EQ(d, "") << layoutName(kind) << " tile " << tile << " yaw " << c.yaw
                             << " pitch " << c.pitch << " " << samplingName(s) << " mip " << mip;
          }
      cache.endFrame();
    }
  }
}

TEST(StreamedMap, DrawsWhatTheFlatMapDrawsWithDuplicationSupersamplingAndAStreamedLevel) {
  // 2 pi / 2048: level 1 (681K texels) is streamed too, and a wide view asks for it.
  const EnvMap m = noiseMap(LayoutKind::Octahedral, kTwoPi / 2048);
  const auto flat = RenderMap::prepare(m);
  TileCache cache(256 << 20, 16, 2);
  auto map = cache.open(memoryTileSource(m, 16));
  EXPECT_EQ(map->residentLevel(), 2);
  const Camera wide{60, 20, 80};
  RenderOptions o = options(Sampling::Bilinear, true);
  ASSERT_EQ(mipLevelFor(*map, wide, o, 200, 120), 1);
  for (Sampling s : {Sampling::Bilinear, Sampling::Bicubic})
    for (int variant = 0; variant < 3; ++variant) {
      o.sampling = s;
      o.pixelDuplication = variant == 1;
      o.supersamples = variant == 2 ? 4 : 1;
      o.fastMath = variant == 2;
      EXPECT_EQ(firstDifference(flatFrame(*flat, wide, o, 200, 120),
                                waitedFrame(*map, wide, o, 200, 120)),
                "")
          << samplingName(s) << " variant " << variant;
    }
}

TEST(StreamedMap, AColdStreamingFrameDrawsTheResidentLevelAtOnceThenTheViewsLevel) {
  // Level 1 streams, levels 2 and coarser are resident from the open; nothing of level 1 is.
  const EnvMap m = noiseMap(LayoutKind::Octahedral, kTwoPi / 2048);
  const auto flat = RenderMap::prepare(m), flat2 = RenderMap::prepare(nextLevel(nextLevel(m)));
  TileCache cache(256 << 20, 16, 2);
  auto map = cache.open(memoryTileSource(m, 16));
  ASSERT_EQ(map->residentLevel(), 2);
  const Camera wide{60, 20, 80};
  const RenderOptions o = options(Sampling::Bilinear, true);
  const int w = 200, h = 120;
  Frame f;
  f.width = w, f.height = h;
  TileUse use;
  // The first frame: all of it from level 2, as a frame of that level draws it, bit for bit.
  StreamedFrame r = renderFrameStreaming(*map, wide, o, f, use);
  EXPECT_EQ(r.viewLevel, 1);
  EXPECT_EQ(r.level, 2);
  EXPECT_FALSE(r.sharp());
  EXPECT_TRUE(use.missed().empty());
  for (std::uint32_t k : use.touched()) EXPECT_GE(k, map->firstTile(2));
  EXPECT_EQ(firstDifference(f, flatFrame(*flat2, wide, options(Sampling::Bilinear), w, h)), "");
  // It asked for the view's tiles of level 1: their prediction.
  const int asked = r.missing;
  EXPECT_GT(asked, 20);
  // A few of them in: still level 2 (drawing level 1 would send most rays down the slow path).
  EXPECT_EQ(cache.publish(3, true), 3);
  cache.endFrame();
  r = renderFrameStreaming(*map, wide, o, f, use);
  EXPECT_EQ(r.level, 2);
  EXPECT_EQ(r.missing, asked - 3);
  // All in: level 1, sharp, the flat map's frame.
  cache.publish(1 << 30, true);
  cache.endFrame();
  r = renderFrameStreaming(*map, wide, o, f, use);
  EXPECT_EQ(r.level, 1);
  EXPECT_TRUE(r.sharp()) << r.missing << " missing";
  EXPECT_EQ(firstDifference(f, flatFrame(*flat, wide, o, w, h)), "");
}

// The working set of a view at level 0 (the tiles a waited frame touched).
std::vector<std::uint32_t> workingSet(const StreamedMap& map, const Camera& c,
                                      const RenderOptions& o, int w, int h) {
  Frame f;
  f.width = w, f.height = h;
  TileUse use;
  renderFrameWaiting(map, c, o, f, use);
  return {use.touched().begin(), use.touched().end()};
}

// Checks that `got` is the level-0 frame except where it is, exactly, the coarse frame, and that
// such pixels exist. Returns how many.
int expectLevelOrCoarse(const Frame& got, const Frame& fine, const Frame& coarse) {
  int fallback = 0;
  for (int y = 0; y < got.height; ++y)
    for (int x = 0; x < got.width; ++x) {
      if (samePixel(got, fine, x, y)) continue;
      EXPECT_TRUE(samePixel(got, coarse, x, y)) << "pixel " << x << ", " << y;
      ++fallback;
    }
  EXPECT_GT(fallback, 0);
  return fallback;
}

TEST(StreamedMap, AMissingTileFallsBackExactlyToTheFinestResidentCoarserLevel) {
  const EnvMap m = noiseMap(LayoutKind::Cross, kTwoPi / 2048);
  const EnvMap m1 = nextLevel(m), m2 = nextLevel(m1);
  const auto flat = RenderMap::prepare(m);
  const auto flat1 = RenderMap::prepare(m1), flat2 = RenderMap::prepare(m2);
  const auto src = memoryTileSource(m, 16);
  const Camera c{20, 10, 50};
  const RenderOptions o = options(Sampling::Bilinear);
  const int w = 160, h = 100;
  const Frame f0 = flatFrame(*flat, c, o, w, h);
  std::vector<std::uint32_t> ws;
  {
    TileCache cache(256 << 20, 16, 2);
    ws = workingSet(*cache.open(src), c, o, w, h);
  }
  ASSERT_GT(ws.size(), 20u);
  const std::uint32_t gone = ws[ws.size() / 2];
  std::vector<std::uint32_t> loaded = ws;
  loaded.erase(std::find(loaded.begin(), loaded.end(), gone));

  TileCache cache(256 << 20, 16, 2);
  auto map = cache.open(src);
  ASSERT_EQ(map->residentLevel(), 2);
  cache.load(*map, loaded);
  Frame f;
  f.width = w, f.height = h;
  TileUse use;
  // Level 1 holds nothing yet: the rays of the missing tile draw from level 2.
  renderFrame(*map, c, o, f, use);
  ASSERT_EQ(use.missed().size(), 1u);
  EXPECT_EQ(use.missed()[0], gone);
  const int fb2 = expectLevelOrCoarse(f, f0, flatFrame(*flat2, c, o, w, h));
  // With level 1 resident where those rays land, they draw from level 1: the same pixels.
  std::vector<std::uint32_t> level1;
  for (std::uint32_t k = map->firstTile(1); k < map->firstTile(2); ++k) level1.push_back(k);
  cache.endFrame();
  cache.load(*map, level1);
  renderFrame(*map, c, o, f, use);
  EXPECT_EQ(expectLevelOrCoarse(f, f0, flatFrame(*flat1, c, o, w, h)), fb2);
  // Once the tile is back, the frame is level 0's.
  cache.load(*map, {&gone, 1});
  renderFrame(*map, c, o, f, use);
  EXPECT_TRUE(use.missed().empty());
  EXPECT_EQ(firstDifference(f, f0), "");
}

TEST(StreamedMap, TheFrameIsTheSameAtEveryBudgetThatHoldsItsWorkingSet) {
  const EnvMap m = noiseMap(LayoutKind::Cross, kTwoPi / 2048);
  const auto src = memoryTileSource(m, 64);
  const auto flat = RenderMap::prepare(m);
  const Camera c{-35, 12, 70};
  const RenderOptions o = options(Sampling::Bilinear, true);
  const int w = 640, h = 400;
  ASSERT_EQ(mipLevelFor(*flat, c, o, w, h), 0);
  auto frameAt = [&](std::int64_t budget, WaitedFrame* r, std::int64_t* permanent) {
    TileCache cache(budget, 64, 2);
    auto map = cache.open(src);
    Frame f = waitedFrame(*map, c, o, w, h, r);
    if (permanent) *permanent = cache.stats().permanentBytes;
    EXPECT_LE(cache.stats().peakBytes, budget);
    // Again, warm: one pass, nothing read.
    WaitedFrame again;
    cache.endFrame();
    EXPECT_EQ(firstDifference(waitedFrame(*map, c, o, w, h, &again), f), "");
    EXPECT_EQ(again.passes, 1);
    EXPECT_EQ(again.tilesRead, 0);
    EXPECT_EQ(again.workingSetTiles, r->workingSetTiles);
    return f;
  };
  WaitedFrame big, small;
  std::int64_t permanent = 0;
  const Frame a = frameAt(std::int64_t(4096) << 20, &big, &permanent);
  // The view's tiles were predicted from its rays and loaded before the first pass: one pass,
  // and not a tile more than it samples.
  EXPECT_EQ(big.passes, 1);
  EXPECT_EQ(big.tilesRead, big.workingSetTiles);
  EXPECT_EQ(big.workingSetBytes, big.workingSetTiles * 64 * 64 * 16);
  ASSERT_LT(permanent + big.workingSetBytes, std::int64_t(64) << 20);
  const Frame b = frameAt(std::int64_t(64) << 20, &small, nullptr);
  EXPECT_EQ(firstDifference(a, b), "");
  EXPECT_EQ(small.workingSetTiles, big.workingSetTiles);
  EXPECT_EQ(firstDifference(a, flatFrame(*flat, c, o, w, h)), "");
  // Below the working set: an error naming the budget needed, and that budget is enough.
  const std::int64_t need = permanent + big.workingSetBytes;
  try {
    frameAt(need - 64 * 64 * 16, &small, nullptr);
    FAIL();
  } catch (const TileBudgetError& e) {
    EXPECT_EQ(e.neededBytes, need);
    EXPECT_EQ(std::string(e.what()).rfind(src->name() + ": the view needs", 0), 0u) << e.what();
  }
  // At exactly that budget the prediction (more than half of it) is skipped: a pass finds what
  // the frame misses, a second draws it, the same frame.
  EXPECT_EQ(firstDifference(frameAt(need, &small, nullptr), a), "");
  EXPECT_EQ(small.passes, 2);
}

TEST(StreamedMap, AFailingTileDrawsCoarserWhenStreamingAndIsAnErrorWhenWaiting) {
  const EnvMap m = noiseMap(LayoutKind::Cube, kTwoPi / 1024);
  const auto flat = RenderMap::prepare(m), flat1 = RenderMap::prepare(nextLevel(m));
  const Camera c{100, -20, 60};
  const RenderOptions o = options(Sampling::Bicubic);
  const int w = 120, h = 90;
  std::vector<std::uint32_t> ws;
  {
    TileCache cache(256 << 20, 16, 2);
    ws = workingSet(*cache.open(memoryTileSource(m, 16)), c, o, w, h);
  }
  auto src = std::make_shared<TestTileSource>(memoryTileSource(m, 16), "bad.exr");
  TileCache cache(256 << 20, 16, 2);
  auto probe = cache.open(src);
  const StreamedMap::Tile bad = probe->tile(ws[ws.size() / 3]);
  probe.reset();
  src->fail(0, bad.tx, bad.ty);
  auto map = cache.open(src);
  Frame f;
  f.width = w, f.height = h;
  TileUse use;
  for (int frame = 0; frame < 4; ++frame) {  // streaming: never waits, never throws
    renderFrameStreaming(*map, c, o, f, use);
    cache.publish(INT_MAX, true);
    cache.endFrame();
  }
  renderFrame(*map, c, o, f, use);
  expectLevelOrCoarse(f, flatFrame(*flat, c, o, w, h), flatFrame(*flat1, c, o, w, h));
  EXPECT_EQ(src->reads(0, bad.tx, bad.ty), 1);
  const auto errors = cache.takeErrors();
  ASSERT_EQ(errors.size(), 1u);
  const std::string want = "bad.exr: level 0 tile (" + std::to_string(bad.tx) + ", " +
                           std::to_string(bad.ty) + "): corrupt compressed data";
  EXPECT_EQ(errors[0], want);
  try {
    waitedFrame(*map, c, o, w, h);
    FAIL();
  } catch (const MapError& e) {
    EXPECT_EQ(std::string(e.what()), want);
  }
  EXPECT_EQ(src->reads(0, bad.tx, bad.ty), 1);
}

}  // namespace
}  // namespace occ
