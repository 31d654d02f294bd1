#include "engine/maps/tile_cache.hpp"

#include "engine/maps/levels.hpp"
#include "tests/maps/tile_test_util.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <random>
#include <shared_mutex>

namespace occ {
namespace {

using testing::patternMap;
using testing::TestTileSource;

constexpr double kDelta = kTwoPi / 1024;  // cross: 1032 x 660 texels, level 1 the first resident

std::shared_ptr<TestTileSource> source(LayoutKind kind = LayoutKind::Cross, int tile = 16,
                                       float seed = 1.0f, const std::string& name = "test.exr") {
  return std::make_shared<TestTileSource>(memoryTileSource(patternMap(kind, kDelta, seed), tile),
                                          name);
}

// Tiles of the levels a map keeps resident (levels of at most kResidentLevelTexels texels, and
// at least the coarsest).
std::int64_t residentTiles(const TileSource& s) {
  std::int64_t n = 0;
  const auto& lv = s.levels();
  for (std::size_t l = 0; l < lv.size(); ++l)
    if (lv[l].layout.texelCount() <= kResidentLevelTexels || l + 1 == lv.size())
      n += std::int64_t(lv[l].tilesX) * lv[l].tilesY;
  return n;
}

std::vector<std::uint32_t> levelKeys(const StreamedMap& m, int level, std::uint32_t from = 0,
                                     std::uint32_t count = ~0u) {
  std::vector<std::uint32_t> k;
  const std::uint32_t n =
      std::uint32_t(m.levels()[std::size_t(level)].tilesX * m.levels()[std::size_t(level)].tilesY);
  for (std::uint32_t i = from; i < n && k.size() < count; ++i) k.push_back(m.firstTile(level) + i);
  return k;
}

// The tile's texels in the pool are the source's, bit for bit.
bool holdsItsTile(const TileCache& cache, const StreamedMap& m, std::uint32_t key) {
  const StreamedMap::Tile t = m.tile(key);
  const std::size_t n = std::size_t(cache.tileSize()) * cache.tileSize() * 4;
  std::vector<float> want(n);
  m.source().readTile(t.level, t.tx, t.ty, want.data());
  std::shared_lock<FrameLock> frame(cache.frameLock());
  const std::int32_t off = m.pages(t.level)[key - m.firstTile(t.level)];
  if (off < 0) return false;
  return std::memcmp(cache.pool() + std::size_t(off) * 4, want.data(), n * sizeof(float)) == 0;
}

TEST(TileCache, RejectsBadTileSizesAndBudgets) {
  EXPECT_THROW(TileCache(1 << 20, 24), std::invalid_argument);
  EXPECT_THROW(TileCache(1 << 20, 8), std::invalid_argument);
  try {
    TileCache c(1000, 16);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("holds no tile of 16 x 16"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(TileCache(std::int64_t(64) << 30, 64), std::invalid_argument);
  TileCache c(std::int64_t(10) * 16 * 16 * 16 + 5, 16);
  EXPECT_EQ(c.slotCount(), 10);
  EXPECT_EQ(c.budgetBytes(), 10 * 4096);
}

TEST(TileCache, OpenReadsTheCoarseLevelsAndKeepsThemResident) {
  auto src = source();
  TileCache cache(64 << 20, 16, 2);
  auto map = cache.open(src);
  const auto& lv = map->levels();
  ASSERT_GE(lv.size(), 5u);
  EXPECT_GT(lv[0].layout.texelCount(), kResidentLevelTexels);
  EXPECT_LE(lv[1].layout.texelCount(), kResidentLevelTexels);
  EXPECT_EQ(map->residentLevel(), 1);
  const std::int64_t n = residentTiles(*src);
  const TileCache::Stats st = cache.stats();
  EXPECT_EQ(st.tilesRead, n);
  EXPECT_EQ(src->totalReads(), n);
  EXPECT_EQ(st.permanentBytes, n * cache.tileBytes());
  EXPECT_EQ(st.residentBytes, st.permanentBytes);
  EXPECT_EQ(st.bytesRead, n * 16 * 16 * 16);
  for (std::uint32_t k = map->firstTile(1); k < map->tileCount(); ++k)
    ASSERT_TRUE(holdsItsTile(cache, *map, k)) << k;
  for (std::uint32_t k = 0; k < map->firstTile(1); ++k) ASSERT_FALSE(cache.resident(*map, k));
  // Closing the map frees every slot.
  map.reset();
  EXPECT_EQ(cache.stats().residentBytes, 0);
}

TEST(TileCache, RefusesAnotherTileSize) {
  TileCache cache(64 << 20, 64, 1);
  try {
    cache.open(source(LayoutKind::Cross, 16, 1.0f, "a.exr"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("a.exr: tiles of 16 texels", 0), 0u) << e.what();
  }
}

TEST(TileCache, CoarseLevelsThatDoNotFitNameTheBudgetNeeded) {
  auto src = source(LayoutKind::Cross, 16, 1.0f, "big.exr");
  const std::int64_t n = residentTiles(*src);
  TileCache cache((n - 1) * 4096, 16, 1);
  try {
    cache.open(src);
    FAIL();
  } catch (const TileBudgetError& e) {
    EXPECT_EQ(e.neededBytes, n * 4096);
    const std::string w = e.what();
    EXPECT_EQ(w.rfind("big.exr: its always-resident coarse levels need", 0), 0u) << w;
    EXPECT_NE(w.find("more than the tile cache's budget of"), std::string::npos) << w;
  }
  EXPECT_EQ(cache.stats().residentBytes, 0);
  TileCache enough(n * 4096, 16, 1);
  EXPECT_NO_THROW(enough.open(src));
}

TEST(TileCache, LoadReadsPublishesAndCountsTheWait) {
  auto src = source();
  TileCache cache(64 << 20, 16, 2);
  auto map = cache.open(src);
  const auto keys = levelKeys(*map, 0, 100, 50);
  cache.load(*map, keys);
  for (std::uint32_t k : keys) {
    EXPECT_TRUE(cache.resident(*map, k));
    EXPECT_TRUE(holdsItsTile(cache, *map, k));
  }
  const TileCache::Stats st = cache.stats();
  EXPECT_EQ(st.tilesRead, residentTiles(*src) + 50);
  EXPECT_GT(st.waitSeconds, 0.0);
  const int reads = src->totalReads();
  cache.load(*map, keys);  // resident: nothing is read again
  EXPECT_EQ(cache.stats().tilesRead, st.tilesRead);
  EXPECT_EQ(src->totalReads(), reads);
}

TEST(TileCache, EvictsTheLeastRecentlyUsedAndNeverAPinnedTile) {
  auto src = source();
  const std::int64_t base = residentTiles(*src);
  TileCache cache((base + 8) * 4096, 16, 2);  // room for 8 tiles beside the coarse levels
  auto map = cache.open(src);
  const auto a = levelKeys(*map, 0, 0, 4), b = levelKeys(*map, 0, 200, 8);
  const std::vector<std::uint32_t> b0(b.begin(), b.begin() + 4), b1(b.begin() + 4, b.end());
  auto allResident = [&](const std::vector<std::uint32_t>& ks, bool want) {
    for (std::uint32_t k : ks)
      if (cache.resident(*map, k) != want) return false;
    return true;
  };
  cache.load(*map, a);
  cache.endFrame();
  // Frame 2 uses a and asks for b: 4 free slots, a is pinned: half of b loads.
  cache.touch(*map, a);
  cache.request(*map, b);
  EXPECT_EQ(cache.publish(INT_MAX, true), 4);
  EXPECT_TRUE(allResident(a, true));
  EXPECT_TRUE(allResident(b0, true));
  EXPECT_TRUE(allResident(b1, false));
  EXPECT_EQ(cache.stats().evictions, 0);
  cache.endFrame();
  // Frame 3: everything resident was used in frame 2, the last completed one: still pinned.
  cache.request(*map, b1);
  EXPECT_EQ(cache.publish(INT_MAX, true), 0);
  EXPECT_TRUE(allResident(b1, false));
  cache.endFrame();
  // Frame 4: nothing pinned; the least recently used (a, touched before b0 was published) go.
  cache.request(*map, b1);
  EXPECT_EQ(cache.publish(INT_MAX, true), 4);
  EXPECT_TRUE(allResident(a, false));
  EXPECT_TRUE(allResident(b, true));
  const TileCache::Stats st = cache.stats();
  EXPECT_EQ(st.evictions, 4);
  EXPECT_EQ(st.residentBytes, cache.budgetBytes());
  EXPECT_EQ(st.peakBytes, cache.budgetBytes());
  for (std::uint32_t k : b) EXPECT_TRUE(holdsItsTile(cache, *map, k));
  // The coarse levels were never candidates.
  for (std::uint32_t k = map->firstTile(1); k < map->tileCount(); ++k)
    ASSERT_TRUE(cache.resident(*map, k));
}

TEST(TileCache, ALoadThatDoesNotFitNamesTheBudgetNeeded) {
  auto src = source(LayoutKind::Cross, 16, 1.0f, "view.exr");
  const std::int64_t base = residentTiles(*src);
  TileCache cache((base + 4) * 4096, 16, 1);
  auto map = cache.open(src);
  try {
    cache.load(*map, levelKeys(*map, 0, 0, 6));
    FAIL();
  } catch (const TileBudgetError& e) {
    EXPECT_EQ(e.neededBytes, (base + 6) * 4096);
    EXPECT_EQ(std::string(e.what()).rfind("view.exr: the view needs", 0), 0u) << e.what();
  }
  EXPECT_EQ(cache.stats().tilesRead, base);  // refused before reading anything
  EXPECT_NO_THROW(cache.load(*map, levelKeys(*map, 0, 0, 4)));
  // Tiles the current frame loaded are its own: more do not fit until the frame ends.
  EXPECT_THROW(cache.load(*map, levelKeys(*map, 0, 4, 1)), TileBudgetError);
  cache.endFrame();
  EXPECT_NO_THROW(cache.load(*map, levelKeys(*map, 0, 4, 4)));
}

TEST(TileCache, AWaitedLoadTakesTheSlotsOfTilesDecodedButNeverPublished) {
  auto src = source();
  const std::int64_t base = residentTiles(*src);
  TileCache cache((base + 4) * 4096, 16, 2);
  auto map = cache.open(src);
  const auto early = levelKeys(*map, 0, 0, 4), later = levelKeys(*map, 0, 300, 4);
  cache.request(*map, early);  // decoded in the background, never published
  for (int i = 0; i < 500 && cache.stats().tilesRead < base + 4; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(cache.stats().tilesRead, base + 4);
  cache.load(*map, later);
  for (std::uint32_t k : later) EXPECT_TRUE(cache.resident(*map, k));
  EXPECT_EQ(cache.publish(INT_MAX, true), 0);  // nothing left of the early tiles
  for (std::uint32_t k : early) EXPECT_FALSE(cache.resident(*map, k));
  EXPECT_EQ(cache.stats().evictions, 4);
  EXPECT_EQ(cache.stats().residentBytes, cache.budgetBytes());
}

// pendingLoads: what a later publish may still bring, exactly, whatever the decoders' timing:
// requested tiles (queued, decoding or decoded) until published; none beyond the slots a request
// could have; a failed tile, once its decode ends, no more.
TEST(TileCache, PendingLoadsCountWhatAPublicationMayStillBring) {
  auto src = source(LayoutKind::Cross, 16, 1.0f, "pending.exr");
  src->setDelay(std::chrono::microseconds(500));
  src->fail(0, 9, 9);
  const std::int64_t base = residentTiles(*src);
  TileCache cache((base + 12) * 4096, 16, 2);
  auto map = cache.open(src);
  EXPECT_EQ(cache.pendingLoads(), 0);
  const auto keys = levelKeys(*map, 0, 0, 10);
  cache.request(*map, keys);
  EXPECT_EQ(cache.pendingLoads(), 10);
  cache.request(*map, keys);  // already loading: nothing more
  EXPECT_EQ(cache.pendingLoads(), 10);
  for (int i = 0; i < 1000 && cache.stats().tilesRead < base + 10; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(cache.stats().tilesRead, base + 10);
  EXPECT_EQ(cache.pendingLoads(), 10);  // decoded, not yet published
  EXPECT_EQ(cache.publish(4, true), 4);
  EXPECT_EQ(cache.pendingLoads(), 6);
  EXPECT_EQ(cache.publish(), 6);
  EXPECT_EQ(cache.pendingLoads(), 0);
  cache.request(*map, keys);  // resident: nothing to load
  EXPECT_EQ(cache.pendingLoads(), 0);
  // 2 slots left, the 10 tiles just published pinned (this frame): the request gets 2.
  cache.touch(*map, keys);
  cache.request(*map, levelKeys(*map, 0, 100, 5));
  EXPECT_EQ(cache.pendingLoads(), 2);
  cache.publish(INT_MAX, true);
  EXPECT_EQ(cache.pendingLoads(), 0);
  // A tile that fails to decode is pending until its decode ends, then never again.
  cache.endFrame(), cache.endFrame(), cache.endFrame();
  const std::vector<std::uint32_t> bad{map->key(0, 9, 9)};
  cache.request(*map, bad);
  EXPECT_EQ(cache.pendingLoads(), 1);
  for (int i = 0; i < 1000 && cache.stats().failures < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(cache.stats().failures, 1);
  EXPECT_EQ(cache.pendingLoads(), 0);
  cache.request(*map, bad);
  EXPECT_EQ(cache.pendingLoads(), 0);
}

TEST(TileCache, AFailedTileIsReportedOnceAndNeverReadAgain) {
  auto src = source(LayoutKind::Cross, 16, 1.0f, "corrupt.exr");
  src->fail(0, 3, 2);
  TileCache cache(64 << 20, 16, 2);
  auto map = cache.open(src);
  const std::uint32_t bad = map->key(0, 3, 2), good = map->key(0, 4, 2);
  const std::vector<std::uint32_t> both{bad, good};
  for (int frame = 0; frame < 5; ++frame) {
    cache.request(*map, both);
    cache.publish(INT_MAX, true);
    cache.endFrame();
  }
  EXPECT_EQ(src->reads(0, 3, 2), 1);
  EXPECT_EQ(src->reads(0, 4, 2), 1);
  EXPECT_TRUE(cache.resident(*map, good));
  EXPECT_FALSE(cache.resident(*map, bad));
  EXPECT_EQ(cache.stats().failures, 1);
  const auto errors = cache.takeErrors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "corrupt.exr: level 0 tile (3, 2): corrupt compressed data");
  EXPECT_TRUE(cache.takeErrors().empty());
  // Waiting for it is an error, with the same message, and no read.
  try {
    cache.load(*map, both);
    FAIL();
  } catch (const MapError& e) {
    EXPECT_EQ(std::string(e.what()), errors[0]);
  }
  EXPECT_EQ(src->reads(0, 3, 2), 1);
}

TEST(TileCache, ACoarseTileThatFailsFailsTheOpen) {
  auto src = source(LayoutKind::Cross, 16, 1.0f, "coarse.exr");
  src->fail(2, 0, 0);
  TileCache cache(64 << 20, 16, 2);
  try {
    cache.open(src);
    FAIL();
  } catch (const MapError& e) {
    EXPECT_EQ(std::string(e.what()), "coarse.exr: level 2 tile (0, 0): corrupt compressed data");
  }
  EXPECT_EQ(cache.stats().residentBytes, 0);
  EXPECT_TRUE(cache.takeErrors().empty());  // reported by the exception
}

TEST(TileCache, ClosingAMapWithLoadsInFlightFreesEverySlot) {
  auto src = source();
  src->setDelay(std::chrono::microseconds(300));
  TileCache cache(64 << 20, 16, 2);
  auto map = cache.open(src);
  cache.request(*map, levelKeys(*map, 0, 0, 200));
  map.reset();  // most of the 200 decodes are still queued or running
  auto other = cache.open(source(LayoutKind::Cube));
  cache.load(*other, levelKeys(*other, 0, 0, 10));
  EXPECT_EQ(cache.publish(INT_MAX, true), 0);
  other.reset();
  // The decodes that were under way when the map closed free their slots as they end.
  for (int i = 0; i < 500 && cache.stats().residentBytes > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(cache.stats().residentBytes, 0);
}

TEST(TileCache, PublishingInOrderDoesNotDependOnTiming) {
  // Two caches, decoders of different speed: the tiles each frame publishes are the same.
  auto resident = [](int threads, std::chrono::microseconds delay) {
    auto src = source();
    src->setDelay(delay);
    TileCache cache(64 << 20, 16, threads);
    auto map = cache.open(src);
    std::vector<std::uint32_t> want = levelKeys(*map, 0, 500, 40);
    std::shuffle(want.begin(), want.end(), std::mt19937(5));
    std::sort(want.begin() + 20, want.end());
    std::vector<std::vector<std::uint32_t>> frames;
    for (int f = 0; f < 6; ++f) {
      std::vector<std::uint32_t> missing;
      for (std::uint32_t k : want)
        if (!cache.resident(*map, k)) missing.push_back(k);
      std::sort(missing.begin(), missing.end());
      cache.request(*map, missing);
      cache.publish(7, true);
      cache.endFrame();
      frames.emplace_back();
      for (std::uint32_t k : want)
        if (cache.resident(*map, k)) frames.back().push_back(k);
    }
    return frames;
  };
  const auto a = resident(1, std::chrono::microseconds(0));
  const auto b = resident(3, std::chrono::microseconds(500));
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 6u);
  EXPECT_EQ(a[0].size(), 7u);
  EXPECT_EQ(a[5].size(), 40u);
}

TEST(TileUse, RecordsEachTileOnceFromManyThreadsAndForgetsTheFrameBefore) {
  TileUse use;
  use.begin(1000);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&use, t] {
      for (std::uint32_t k = 0; k < 1000; k += 1 + std::uint32_t(t)) use.touch(k);
      use.miss(7);
    });
  for (auto& t : threads) t.join();
  use.finish();
  std::vector<std::uint32_t> all(1000);
  std::iota(all.begin(), all.end(), 0u);
  EXPECT_EQ(std::vector<std::uint32_t>(use.touched().begin(), use.touched().end()), all);
  ASSERT_EQ(use.missed().size(), 1u);
  EXPECT_EQ(use.missed()[0], 7u);
  use.begin(10);
  use.touch(3);
  use.touch(3);
  use.finish();
  ASSERT_EQ(use.touched().size(), 1u);
  EXPECT_TRUE(use.missed().empty());
}

// Several maps, a budget of a few tiles beyond the coarse levels, threads requesting,
// publishing, touching and waiting at random: the budget holds at every step, and every tile a
// page table points at holds its own texels (no slot was reused while published).
TEST(TileCache, StressRandomUseOfSeveralMapsKeepsTheBudget) {
  std::vector<std::shared_ptr<TestTileSource>> srcs{source(LayoutKind::Cross, 16, 1.0f, "a.exr"),
                                                    source(LayoutKind::Cube, 16, 2.0f, "b.exr"),
                                                    source(LayoutKind::LatLong, 16, 3.0f, "c.exr")};
  srcs[1]->fail(0, 1, 1);
  std::int64_t base = 0;
  for (const auto& s : srcs) base += residentTiles(*s);
  TileCache cache((base + 24) * 4096, 16, 2);
  std::vector<std::shared_ptr<const StreamedMap>> maps;
  for (const auto& s : srcs) maps.push_back(cache.open(s));
  std::atomic<bool> over{false};
  std::atomic<int> refused{0};
  auto walk = [&](unsigned seed) {
    std::mt19937 rng(seed);
    for (int it = 0; it < 300; ++it) {
      const StreamedMap& m = *maps[rng() % maps.size()];
      const int tilesX = m.levels()[0].tilesX, tilesY = m.levels()[0].tilesY;
      const int x0 = int(rng() % unsigned(tilesX - 3)), y0 = int(rng() % unsigned(tilesY - 3));
      std::vector<std::uint32_t> keys;
      for (int y = y0; y < y0 + 3; ++y)
        for (int x = x0; x < x0 + 3; ++x) keys.push_back(m.key(0, x, y));
      switch (rng() % 4) {
        case 0:
          cache.touch(m, keys);
          break;
        case 1:
          cache.request(m, keys);
          break;
        case 2:
          cache.publish(int(rng() % 6), rng() % 2 == 0);
          break;
        default:
          try {
            cache.load(m, {keys.data(), 2});
          } catch (const TileBudgetError&) {
            ++refused;
          } catch (const MapError&) {  // b.exr's failing tile
          }
      }
      if (rng() % 5 == 0) cache.endFrame();
      if (cache.stats().residentBytes > cache.budgetBytes()) over = true;
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < 4; ++t) threads.emplace_back(walk, 11 + t);
  for (auto& t : threads) t.join();
  EXPECT_FALSE(over.load());
  const TileCache::Stats st = cache.stats();
  EXPECT_LE(st.peakBytes, cache.budgetBytes());
  EXPECT_GT(st.evictions, 0);
  cache.publish(INT_MAX, true);
  for (const auto& m : maps)
    for (std::uint32_t k = 0; k < m->tileCount(); ++k)
      if (cache.resident(*m, k)) {
        ASSERT_TRUE(holdsItsTile(cache, *m, k)) << k;
      }
  maps.clear();
  EXPECT_EQ(cache.stats().residentBytes, 0);
}

}  // namespace
}  // namespace occ
