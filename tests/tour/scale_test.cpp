// Scale: a 200-node tour walked end to end stays within the node cache's budget, and a frame's
// work does not grow with the number of nodes. TourScale runs always, with tiny in-memory maps;
// TourBench walks a generated tour of real map files (tools/gen_tour.py) and prints the figures:
//   OCC_TOUR_BENCH=/tmp/t200/tour.yaml [OCC_TOUR_BENCH_BUDGET_MIB=64]
//     build/tests/occ_test_tour --gtest_filter='TourBench.*'
#include "engine/tour/session.hpp"

#include "tests/tour/test_maps.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace occ;

namespace {

// A cols x rows grid, row-major ids n000.., 2 m apart, each linked to its 4 neighbours with
// directions from the positions (as tools/gen_tour.py writes it).
std::string gridTour(int n, int cols) {
  std::string t =
      "occ_tour: 1\ndefaults:\n  transition: {type: zoom-blend, duration: 0.3}\nnodes:\n";
  const int rows = (n + cols - 1) / cols;
  char buf[160];
  for (int i = 0; i < n; ++i) {
    const int r = i / cols, c = i % cols;
    std::snprintf(
        buf, sizeof buf,
        "  - {id: n%03d, map: maps/c%d.exr, position: [%d, 1.6, %d], north: %d, hotspots: [", i,
        1 + i % 7, 2 * c, -2 * r, (i * 37) % 360 - 180);
    t += buf;
    bool first = true;
    const int d[4][2] = {{0, 1}, {0, -1}, {1, 0}, {-1, 0}};
    for (const auto& o : d) {
      const int rr = r + o[0], cc = c + o[1], j = rr * cols + cc;
      if (rr < 0 || rr >= rows || cc < 0 || cc >= cols || j >= n) continue;
      std::snprintf(buf, sizeof buf, "%s{id: to-n%03d, target: n%03d}", first ? "" : ", ", j, j);
      t += buf;
      first = false;
    }
    t += "]}\n";
  }
  return t;
}

// The boustrophedon order through a grid: each node adjacent to the one before.
std::vector<int> snake(int n, int cols) {
  std::vector<int> order;
  const int rows = (n + cols - 1) / cols;
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < cols; ++k) {
      const int c = r % 2 ? cols - 1 - k : k;
      if (r * cols + c < n) order.push_back(r * cols + c);
    }
  return order;
}

TEST(TourScale, TwoHundredNodesWalkedEndToEndStayWithinTheBudget) {
  const int n = 200, cols = 20;
  TourLoadOptions lo;
  lo.checkMapFiles = false;
  TourLoad l = parseTour(gridTour(n, cols), std::string(OCC_TEST_TMP) + "/scale/tour.yaml", lo);
  ASSERT_TRUE(l.ok()) << joinDiagnostics(l.diagnostics);
  // Each node its own path (the maps are in memory): 200 distinct cache entries.
  for (int i = 0; i < n; ++i) {
    // Appended in two steps: `"#" + std::to_string(i)` trips GCC 12's -Wrestrict false positive
    // (https://gcc.gnu.org/bugzilla/show_bug.cgi?id=105329).
    l.tour.nodes[i].map += '#';
    l.tour.nodes[i].map += std::to_string(i);
  }
  auto tour = std::make_shared<const Tour>(std::move(l.tour));

  occ::test::FakeMaps fake;
  NodeCacheOptions co;
  co.source = fake.source();
  co.budgetBytes = 8 * loadPeakBytesEstimate(fake.layout);  // a handful of maps of 200
  NodeCache cache(*tour, co);
  SessionOptions so;
  so.width = 32;
  so.height = 24;
  Session s(tour, cache, so);
  Frame f;
  const auto order = snake(n, cols);
  ASSERT_EQ(int(order.size()), n);
  int frames = 0, maxLayers = 0;
  for (size_t k = 1; k < order.size(); ++k) {
    char id[16];
    std::snprintf(id, sizeof id, "to-n%03d", order[k]);
    ASSERT_TRUE(s.follow(id)) << "at " << s.node().id << " no " << id;
    // The background thread's opens finish before each frame, so that which maps are open (and
    // so the evictions) does not depend on how fast it was.
    cache.drain();
    do {
      s.advance(0.1);
      s.lookBy(3, 0);
      cache.drain();
      const SessionRenderInfo info = s.render(RenderOptions{}, f);
      maxLayers = std::max(maxLayers, info.layersRendered);
      ++frames;
    } while (s.inTransition());
    ASSERT_EQ(s.currentNode(), order[k]);
    const NodeCacheStats st = cache.stats();
    ASSERT_LE(st.memoryBytes, co.budgetBytes) << "after node " << k;
  }
  cache.drain();
  const NodeCacheStats st = cache.stats();
  EXPECT_LE(st.peakMemoryBytes, co.budgetBytes);
  EXPECT_FALSE(st.overBudget);
  EXPECT_GE(st.evictions, n - 8);  // the walk went through many times the budget
  std::printf("200-node walk: %d loads, %d evictions, %d prefetch hits, %d blocking waits\n",
              st.loads, st.evictions, st.prefetchHits, st.blockingWaits);
  EXPECT_LT(st.resident, n / 10);  // a few maps in memory, not the tour
  EXPECT_EQ(maxLayers, 2);         // a frame renders at most the two nodes of a transition
  EXPECT_EQ(frames, (n - 1) * 3);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

TEST(TourBench, WalkAGeneratedTour) {
  const char* path = std::getenv("OCC_TOUR_BENCH");
  if (!path) GTEST_SKIP() << "set OCC_TOUR_BENCH to a tour from tools/gen_tour.py";
  const char* mib = std::getenv("OCC_TOUR_BENCH_BUDGET_MIB");
  const std::int64_t budget = std::int64_t(mib ? std::atof(mib) : 64.0) * 1024 * 1024;
  auto tour = std::make_shared<const Tour>(loadTourOrThrow(path));
  NodeCacheOptions co;
  co.budgetBytes = budget;
  NodeCache cache(*tour, co);
  SessionOptions so;
  so.width = 640;
  so.height = 360;
  Session s(tour, cache, so);
  const RenderOptions ro = qualityPreset("balanced");
  Frame f;
  // The walk: breadth-first order over the links, each step a follow() to a neighbour of the
  // current node; when none is unvisited, goTo() the next unvisited node.
  const int n = int(tour->nodes.size());
  std::vector<bool> seen(n, false);
  seen[s.currentNode()] = true;
  std::vector<double> msFirst, msLast, msAll;
  int waited = 0, visited = 1;
  auto frame = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    const SessionRenderInfo info = s.render(ro, f);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (info.waitedForLoad) ++waited;
    msAll.push_back(ms);
    if (visited <= 10) msFirst.push_back(ms);
    if (visited > n - 10) msLast.push_back(ms);
  };
  frame();
  while (visited < n) {
    int next = -1;
    for (const auto& h : s.node().hotspots)
      if (h.isLink() && !seen[h.targetIndex]) {
        next = h.targetIndex;
        s.follow(h.id);
        break;
      }
    if (next < 0) {
      for (int i = 0; i < n && next < 0; ++i)
        if (!seen[i]) next = i;
      s.goTo(tour->nodes[next].id);
    }
    seen[next] = true;
    ++visited;
    // Frames at 30 Hz through the transition, then a second of looking around.
    for (int i = 0; i < 45; ++i) {
      s.advance(1.0 / 30.0);
      s.lookBy(1.0, 0.0);
      frame();
    }
    ASSERT_LE(cache.stats().memoryBytes, budget);
  }
  const NodeCacheStats st = cache.stats();
  std::printf(
      "{\"nodes\": %d, \"frames\": %zu, \"size\": \"%dx%d\", \"budget_mib\": %.1f, "
      "\"peak_mib\": %.1f, \"end_mib\": %.1f, \"over_budget\": %s, \"loads\": %d, "
      "\"evictions\": %d, \"prefetch_hits\": %d, \"blocking_waits\": %d, \"frames_waited\": %d, "
      "\"ms_per_frame_first10\": %.2f, \"ms_per_frame_last10\": %.2f, \"ms_per_frame_all\": "
      "%.2f}\n",
      n, msAll.size(), so.width, so.height, budget / 1048576.0, st.peakMemoryBytes / 1048576.0,
      st.memoryBytes / 1048576.0, st.overBudget ? "true" : "false", st.loads, st.evictions,
      st.prefetchHits, st.blockingWaits, waited, median(msFirst), median(msLast), median(msAll));
  EXPECT_LE(st.peakMemoryBytes, budget);
  EXPECT_FALSE(st.overBudget);
  EXPECT_EQ(visited, n);
  // Time per frame does not grow with the nodes walked (a loose bound: the machine is shared).
  EXPECT_LT(median(msLast), 2.0 * median(msFirst) + 1.0);
}

}  // namespace
