// The node cache: budget, LRU eviction, background prefetch, failures, and that a wait never
// queues behind a prefetch.
#include "engine/tour/node_cache.hpp"

#include "tests/tour/test_maps.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace occ;
using occ::test::FakeMaps;

namespace {

std::vector<std::string> paths(std::initializer_list<const char*> names) {
  std::vector<std::string> p;
  for (const char* n : names) p.push_back(std::string("/maps/") + n + ".exr");
  return p;
}

// The bytes one prepared tiny map occupies, and what a load reserves while it runs.
std::int64_t residentBytes() {
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  o.background = false;
  NodeCache c(paths({"c1"}), o);
  c.wait(0);
  return c.stats().memoryBytes;
}

TEST(NodeCache, EstimatesBoundTheActualSize) {
  const std::int64_t a = residentBytes();
  const Layout l = occ::test::tinyLayout();
  EXPECT_GT(a, l.texelCount() * 16);  // RGBA float at least
  EXPECT_LE(a, renderMapBytesEstimate(l));
  EXPECT_GT(loadPeakBytesEstimate(l), renderMapBytesEstimate(l));
}

TEST(NodeCache, LeastRecentlyUsedIsEvictedWithinTheBudget) {
  const std::int64_t a = residentBytes();
  const std::int64_t e = loadPeakBytesEstimate(occ::test::tinyLayout());
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  o.background = false;
  o.budgetBytes = a + e;  // one map resident while another loads: at most two at a time
  NodeCache c(paths({"c1", "c2", "c3", "c4"}), o);
  ASSERT_TRUE(c.wait(0));
  ASSERT_TRUE(c.wait(1));
  EXPECT_EQ(c.stats().resident, 2);
  ASSERT_TRUE(c.get(0));  // 0 is now more recent than 1
  ASSERT_TRUE(c.wait(2));
  EXPECT_EQ(c.status(0), NodeStatus::Ready);
  EXPECT_EQ(c.status(1), NodeStatus::Absent);  // the least recently used went
  EXPECT_EQ(c.status(2), NodeStatus::Ready);
  ASSERT_TRUE(c.wait(3));
  EXPECT_EQ(c.status(0), NodeStatus::Absent);
  EXPECT_EQ(c.status(2), NodeStatus::Ready);
  const NodeCacheStats s = c.stats();
  EXPECT_EQ(s.loads, 4);
  EXPECT_EQ(s.evictions, 2);
  EXPECT_EQ(s.resident, 2);
  EXPECT_LE(s.peakMemoryBytes, o.budgetBytes);
  EXPECT_EQ(s.memoryBytes, 2 * a);
  EXPECT_FALSE(s.overBudget);
  EXPECT_EQ(fake.loads.load(), 4);
  // get() without a background thread never loads.
  EXPECT_EQ(c.get(1), nullptr);
  EXPECT_EQ(c.status(1), NodeStatus::Absent);
}

TEST(NodeCache, NodesSharingAMapShareOneCopy) {
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  o.background = false;
  NodeCache c({"/m/c1.exr", "/m/c1.exr"}, o);
  auto m0 = c.wait(0);
  auto m1 = c.wait(1);
  EXPECT_EQ(m0, m1);
  EXPECT_EQ(fake.loads.load(), 1);
}

TEST(NodeCache, PrefetchLoadsInTheBackgroundAndGetNeverBlocks) {
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  NodeCache c(paths({"c1", "c2", "c3"}), o);
  c.prefetch({1, 2});
  c.drain();
  EXPECT_EQ(c.status(0), NodeStatus::Absent);
  EXPECT_EQ(c.status(1), NodeStatus::Ready);
  EXPECT_EQ(c.status(2), NodeStatus::Ready);
  EXPECT_TRUE(c.get(1));
  EXPECT_EQ(c.stats().prefetchHits, 1);
  // get() of an absent map returns at once and queues it.
  EXPECT_EQ(c.get(0), nullptr);
  c.drain();
  EXPECT_EQ(c.status(0), NodeStatus::Ready);
  EXPECT_EQ(c.stats().blockingWaits, 0);
}

TEST(NodeCache, WaitLoadsItsOwnMapInsteadOfQueueingBehindAPrefetch) {
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  NodeCache c(paths({"slow1", "c2"}), o);
  c.prefetch({0, 1});
  // The background thread is now stuck in the slow map's load.
  while (fake.gate.waiting.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(c.status(0), NodeStatus::Loading);
  auto m = c.wait(1);  // must not wait for the slow one (the gate is still closed)
  ASSERT_TRUE(m);
  EXPECT_EQ(c.status(0), NodeStatus::Loading);
  EXPECT_EQ(c.stats().blockingWaits, 1);
  fake.gate.release();
  EXPECT_TRUE(c.wait(0));  // waits for the background load already under way
  EXPECT_EQ(fake.loads.load(), 2);
}

TEST(NodeCache, AFailedLoadIsReportedAndStays) {
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  NodeCache c(paths({"fail", "c2"}), o);
  EXPECT_EQ(c.wait(0), nullptr);
  EXPECT_EQ(c.status(0), NodeStatus::Failed);
  EXPECT_EQ(c.error(0), "/maps/fail.exr: not an OpenEXR file");
  EXPECT_EQ(c.wait(0), nullptr);
  EXPECT_EQ(fake.loads.load(), 1);  // not retried on every frame
  EXPECT_TRUE(c.wait(1));
  EXPECT_THROW(c.status(2), std::out_of_range);
}

TEST(NodeCache, AMapLargerThanTheBudgetFailsWithAMessage) {
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  o.budgetBytes = 1000;
  NodeCache c(paths({"c1"}), o);
  EXPECT_EQ(c.wait(0), nullptr);
  EXPECT_NE(c.error(0).find("more than the node cache's budget"), std::string::npos) << c.error(0);
  EXPECT_EQ(fake.loads.load(), 0);  // refused before reading anything
}

TEST(NodeCache, PrefetchesNeverEvictPinnedMapsNorEachOther) {
  const std::int64_t a = residentBytes();
  const std::int64_t e = loadPeakBytesEstimate(occ::test::tinyLayout());
  FakeMaps fake;
  NodeCacheOptions o;
  o.source = fake.source();
  o.budgetBytes = a + e;
  NodeCache c(paths({"c1", "c2", "c3", "c4"}), o);
  ASSERT_TRUE(c.wait(0));
  c.setPinned({0});
  c.prefetch({1, 2, 3});
  c.drain();
  EXPECT_EQ(c.status(0), NodeStatus::Ready);   // pinned: kept
  EXPECT_EQ(c.status(1), NodeStatus::Ready);   // fits beside it
  EXPECT_EQ(c.status(2), NodeStatus::Absent);  // would evict 0 or 1: skipped
  EXPECT_EQ(c.status(3), NodeStatus::Absent);
  EXPECT_LE(c.stats().peakMemoryBytes, o.budgetBytes);
  // A demand load may evict a prefetched map (not the pinned one).
  ASSERT_TRUE(c.wait(3));
  EXPECT_EQ(c.status(0), NodeStatus::Ready);
  EXPECT_EQ(c.status(1), NodeStatus::Absent);
  EXPECT_LE(c.stats().peakMemoryBytes, o.budgetBytes);
}

}  // namespace
