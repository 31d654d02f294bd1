// A walkthrough over tiled map files streamed through one tile cache: the frames of a waiting
// session (the default) do not depend on the budget; a streaming session (occ play --stream, the
// window) never waits, draws coarser while tiles load and sharpens over the frames after a
// transition, reproducibly, to exactly the waiting session's frames.
#include "engine/maps/map_file.hpp"
#include "engine/tour/session.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

using namespace occ;

namespace {

const std::string kDir = std::string(OCC_TEST_TMP) + "/session_stream";

// Texels that differ from their neighbours, different per map (seed).
EnvMap noise(double delta, std::uint32_t seed) {
  EnvMap m = EnvMap::allocate(Layout::fromDelta(LayoutKind::Cross, delta, kRenderGuard));
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i) {
      std::uint32_t h = (std::uint32_t(i) * 2654435761u) ^ (std::uint32_t(j) * 40503u) ^ seed;
      float* t = m.texel(i, j);
      for (int c = 0; c < 3; ++c) {
        h = h * 1664525u + 1013904223u;
        t[c] = 0.25f + float(h >> 8) / float(1 << 24);
      }
    }
  return m;
}

// Two 2048-wide cross maps, written once per test run.
std::shared_ptr<const Tour> streamTour() {
  static std::shared_ptr<const Tour> tour = [] {
    std::filesystem::create_directories(kDir);
    writeMap(noise(kTwoPi / 2048, 1), kDir + "/a.exr");
    writeMap(noise(kTwoPi / 2048, 77), kDir + "/b.exr");
    const char* text = R"(occ_tour: 1
defaults:
  transition: {type: blend, duration: 0.2}
nodes:
  - id: a
    map: a.exr
    view: {yaw: 0, pitch: 0, fov: 60}
    hotspots: [{id: to-b, target: b, yaw: 40, pitch: 0}]
  - id: b
    map: b.exr
    view: {yaw: 0, pitch: 0, fov: 60}
    hotspots: [{id: to-a, target: a, yaw: 0, pitch: 0}]
)";
    TourLoad l = parseTour(text, kDir + "/tour.yaml", {});
    EXPECT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
    return std::make_shared<const Tour>(std::move(l.tour));
  }();
  return tour;
}

struct Walk {
  std::vector<Frame> frames;  // from the click on, one every 1/30 s
  std::vector<SessionRenderInfo> info;
  TileCache::Stats stats;
};

// Frames of the walk a -> b: at a (streaming: until sharp, then `settle` frames more), then the
// click and `after` frames. prefetch: the session requests the arrival views' tiles at a.
// callerPrefetches: the session's own prefetch is off and the caller calls prefetchArrivals
// after each frame at a, as a renderer that draws the session's layers itself does.
Walk walk(std::int64_t budgetMib, int streamTiles, int after, bool prefetch = false, int settle = 0,
          bool callerPrefetches = false) {
  TileCache tiles(budgetMib << 20);
  NodeCacheOptions co;
  co.tiles = &tiles;
  co.background = false;
  co.budgetBytes = budgetMib << 20;
  auto tour = streamTour();
  NodeCache cache(*tour, co);
  SessionOptions so;
  so.width = 480;
  so.height = 300;
  if (streamTiles >= 0) {
    so.waitForTiles = false;
    so.publishPerFrame = streamTiles;
    so.publishInOrder = true;
  }
  Walk r;
  {
    Session s(tour, cache, so);
    s.setPrefetchArrivalTiles(prefetch);
    const RenderOptions ro = qualityPreset("balanced");
    Frame f;
    s.render(ro, f);  // at a; settles its tiles when streaming
    for (int k = 0; k < 200 && streamTiles >= 0 && !s.render(ro, f).sharp; ++k) {
    }
    for (int k = 0; k < settle; ++k) {
      s.render(ro, f);
      if (callerPrefetches) s.prefetchArrivals(ro);
    }
    EXPECT_TRUE(s.follow("to-b"));
    for (int k = 0; k < after; ++k) {
      r.info.push_back(s.render(ro, f));
      r.frames.push_back(f);
      s.advance(1.0 / 30);
    }
  }
  r.stats = tiles.stats();
  return r;
}

double rmse(const Frame& a, const Frame& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i)
    s += double(a.rgb[i] - b.rgb[i]) * (a.rgb[i] - b.rgb[i]);
  return std::sqrt(s / double(a.rgb.size()));
}

bool same(const Frame& a, const Frame& b) {
  return a.rgb.size() == b.rgb.size() &&
         std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(SessionStream, WaitingFramesDoNotDependOnTheBudget) {
  const Walk big = walk(4096, -1, 12), small = walk(64, -1, 12);
  ASSERT_EQ(big.frames.size(), small.frames.size());
  for (std::size_t k = 0; k < big.frames.size(); ++k) {
    EXPECT_TRUE(same(big.frames[k], small.frames[k])) << "frame " << k;
    EXPECT_TRUE(big.info[k].sharp) << "frame " << k;
  }
  // At the click the target has weight 0 (not drawn); the next frame reads its tiles.
  EXPECT_EQ(big.info[0].tilesRead, 0);
  EXPECT_GT(big.info[1].tilesRead, 0);
  EXPECT_LE(small.stats.peakBytes, std::int64_t(64) << 20);
}

TEST(SessionStream, StreamedFramesSharpenAfterATransitionReproducibly) {
  const int after = 60, n = 2;
  const Walk ref = walk(1024, -1, after);
  const Walk a = walk(1024, n, after), b = walk(1024, n, after);
  // The first frame that shows the target (the one after the click, where its weight is 0)
  // draws it from its coarse levels, open since the click; nothing waits.
  EXPECT_FALSE(a.info[0].drewTarget);
  EXPECT_TRUE(a.info[1].drewTarget);
  EXPECT_FALSE(a.info[1].targetSharp);
  // ... all of it from a resident coarse level, not its view's level lane by lane.
  EXPECT_GT(a.info[1].targetLevel, a.info[1].targetViewLevel);
  EXPECT_GE(a.info[1].targetViewLevel, 0);
  EXPECT_EQ(a.stats.waitSeconds, 0.0);
  int publishedMax = 0;
  for (const auto& i : a.info) publishedMax = std::max<int>(publishedMax, int(i.tilesRead));
  EXPECT_EQ(publishedMax, n);  // at most N tile reads complete a frame
  // Reproducible: the same frames, bit for bit, run after run.
  for (int k = 0; k < after; ++k) EXPECT_TRUE(same(a.frames[k], b.frames[k])) << "frame " << k;
  // After the transition (0.2 s: frame 6 on) the view is still: the error against the waiting
  // frames never grows and reaches exactly 0.
  double last = 1e30;
  int sharpFrom = -1, coarser = 0;
  for (int k = 7; k < after; ++k) {
    const double e = rmse(a.frames[k], ref.frames[k]);
    EXPECT_LE(e, last) << "frame " << k;
    last = e;
    if (e > 0) ++coarser;
    if (e == 0 && sharpFrom < 0) sharpFrom = k;
  }
  EXPECT_GT(coarser, 0) << "nothing streamed: the view's tiles were resident already";
  ASSERT_GE(sharpFrom, 0) << "never reached full sharpness";
  for (int k = sharpFrom; k < after; ++k) {
    EXPECT_TRUE(same(a.frames[k], ref.frames[k])) << "frame " << k;
    EXPECT_TRUE(a.info[k].sharp) << "frame " << k;
    EXPECT_EQ(a.info[k].targetLevel, a.info[k].targetViewLevel) << "frame " << k;
  }
  std::printf(
      "streamed %d tiles a frame: coarser for %d frames after the transition, sharp from "
      "frame %d\n",
      n, coarser, sharpFrom);
}

TEST(SessionStream, ArrivalTilesArePrefetchedAtTheNodeBefore) {
  const Walk cold = walk(1024, 6, 2), warm = walk(1024, 6, 2, true, 60);
  ASSERT_GT(cold.info[1].tilesMissing, 0);
  EXPECT_LT(warm.info[1].tilesMissing * 4, cold.info[1].tilesMissing)
      << "cold " << cold.info[1].tilesMissing << " tiles missing, prefetched "
      << warm.info[1].tilesMissing;
  // The window's GPU path draws the layers itself and asks for the arrival tiles the same way.
  const Walk byCaller = walk(1024, 6, 2, false, 60, true);
  EXPECT_LT(byCaller.info[1].tilesMissing * 4, cold.info[1].tilesMissing)
      << "cold " << cold.info[1].tilesMissing << " tiles missing, prefetched by the caller "
      << byCaller.info[1].tilesMissing;
}
