// Views moved at random over several streamed maps from several threads, with a budget of a few
// dozen tiles beyond the maps' coarse levels: the budget holds after every frame and, once the
// walk is over, a waited frame of each map is still exactly its flat frame. Also run under
// ThreadSanitizer (tools/setup.sh sanitize: build-tsan/), where every thread is a std::thread.
#include "engine/render/raycaster.hpp"
#include "engine/render/streamed_render.hpp"
#include "tests/render/stream_test_util.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

namespace occ {
namespace {

TEST(StreamedMapStress, RandomViewsOverSeveralMapsFromSeveralThreadsKeepTheBudget) {
  const LayoutKind kinds[] = {LayoutKind::Cross, LayoutKind::Octahedral, LayoutKind::Cube};
  std::vector<EnvMap> envs;
  for (LayoutKind k : kinds) envs.push_back(testing::noiseMap(k, kTwoPi / 1024));
  std::vector<std::shared_ptr<const TileSource>> srcs;
  std::int64_t permanent = 0;
  {
    TileCache probe(256 << 20, 16, 1);
    for (const EnvMap& m : envs) {
      srcs.push_back(memoryTileSource(m, 16));
      auto map = probe.open(srcs.back());
    }
    permanent = probe.stats().peakBytes;  // each map's coarse levels, opened one at a time
  }
  TileCache cache(std::int64_t(3) * permanent + 64 * 4096, 16, 2);
  std::vector<std::shared_ptr<const StreamedMap>> maps;
  for (const auto& s : srcs) maps.push_back(cache.open(s));
  ASSERT_EQ(cache.stats().residentBytes, cache.stats().permanentBytes);

  std::atomic<int> overBudget{0}, notFinite{0};
  auto walk = [&](unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    Frame f;
    TileUse use;
    for (int it = 0; it < 120; ++it) {
      const StreamedMap& map = *maps[rng() % maps.size()];
      const Camera c{360 * u(rng), 180 * u(rng) - 90, 20 + 100 * u(rng)};
      RenderOptions o;
      o.sampling = rng() % 2 ? Sampling::Bilinear : Sampling::Bicubic;
      o.mipmap = rng() % 3 != 0;
      o.threads = 1;  // the threads are the walks'
      f.width = 64, f.height = 48;
      renderFrameStreaming(map, c, o, f, use);
      for (float v : f.rgb)
        if (!std::isfinite(v)) ++notFinite;
      cache.publish(int(rng() % 8), rng() % 2 == 0);
      cache.endFrame();
      if (cache.stats().residentBytes > cache.budgetBytes()) ++overBudget;
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < 3; ++t) threads.emplace_back(walk, 21 + t);
  for (auto& t : threads) t.join();
  EXPECT_EQ(overBudget.load(), 0);
  EXPECT_EQ(notFinite.load(), 0);
  const TileCache::Stats st = cache.stats();
  EXPECT_LE(st.peakBytes, cache.budgetBytes());
  EXPECT_GT(st.evictions, 0);
  EXPECT_EQ(st.failures, 0);

  for (std::size_t k = 0; k < maps.size(); ++k) {
    cache.endFrame();
    cache.endFrame();  // nothing of the walk pinned any more
    RenderOptions o;
    o.mipmap = false;
    o.threads = 1;
    const Camera c{30.0 * double(k), 10, 25};
    Frame a, b;
    b.width = 48, b.height = 32;
    TileUse use;
    renderFrameWaiting(*maps[k], c, o, b, use);
    renderFrame(*RenderMap::prepare(envs[k]), c, o, 48, 32, a);
    EXPECT_EQ(testing::firstDifference(a, b), "") << layoutName(kinds[k]);
  }
}

}  // namespace
}  // namespace occ
