// The paper's Table 1 (Section 4.1) from engine/geometry/stats.hpp.
#include "engine/geometry/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace occ {
namespace {

struct PaperRow {
  long samples;
  double total, min, max, avg, dev;
};

// Table 1 as printed (Sample #, Total, Min., Max, Avg., Dev.).
const std::map<std::string, PaperRow> kPaper = {
    {"cube", {239756, 12.573205, 0.000019, 0.000100, 0.000052, 0.000020}},
    {"cylinder90", {125600, 8.888219, 0.000036, 0.000100, 0.000071, 0.000021}},
    {"latlong", {197192, 12.566737, 0.000001, 0.000100, 0.000064, 0.000031}},
    {"cross", {159764, 12.559790, 0.000036, 0.000100, 0.000079, 0.000019}},
    {"octahedral", {197192, 12.566234, 0.000023, 0.000100, 0.000064, 0.000020}},
};

double round6(double x) { return std::round(x * 1e6) / 1e6; }

TEST(Table1, MatchesThePaper) {
  int matched = 0;
  for (const SolidAngleStats& r : table1(0.01)) {
    auto it = kPaper.find(r.map);
    if (it == kPaper.end()) continue;
    ++matched;
    const PaperRow& p = it->second;
    SCOPED_TRACE(r.map);
    EXPECT_DOUBLE_EQ(round6(r.min), p.min);
    EXPECT_DOUBLE_EQ(round6(r.max), p.max);
    EXPECT_DOUBLE_EQ(round6(r.avg), p.avg);
    EXPECT_DOUBLE_EQ(round6(r.dev), p.dev);
    EXPECT_NEAR(r.total, p.total, 0.01);
    EXPECT_NEAR(double(r.samples) / p.samples, 1.0, 0.002);
  }
  EXPECT_EQ(matched, 5);
}

TEST(Table1, OurCountsAndCoverage) {
  std::map<std::string, SolidAngleStats> rows;
  for (const auto& r : table1(0.01)) rows[r.map] = r;
  EXPECT_EQ(rows["cube"].samples, 240000);
  EXPECT_EQ(rows["cross"].samples, 159824);
  EXPECT_EQ(rows["latlong"].samples, 197192);
  EXPECT_EQ(rows["octahedral"].samples, 2 * 314 * 314);
  EXPECT_NEAR(rows["cylinder90"].covered, 70.71, 0.01);
  EXPECT_NEAR(rows["cross"].covered, 99.93, 0.01);
  // The used region of the cross layout is 2/pi of the cylinder maps (Section 3.2.2).
  EXPECT_NEAR(double(rows["cross"].samples) / (2 * 628 * 200), 2 / kPi, 0.002);
  EXPECT_NEAR(double(rows["clover"].samples) / (2 * 314 * 314), 8 / (kPi * kPi), 0.003);
  // texels counts everything stored, the guard band too.
  EXPECT_EQ(rows["cross"].texels, std::int64_t(628 + 8) * 2 * (200 + 8));
  EXPECT_EQ(rows["latlong"].texels, 197192);
  EXPECT_NEAR(rows["cross"].usedFraction, 159824.0 / ((628 + 8) * 2 * (200 + 8)), 1e-12);
  for (const auto& [name, r] : rows) {
    EXPECT_GT(r.usedFraction, 0.0) << name;
    EXPECT_LE(r.usedFraction, 1.0) << name;
  }
}

TEST(Table1, EqualAreaOccHasNoDeviation) {
  for (double delta : {0.003, 0.01, 0.04}) {
    const SolidAngleStats s = solidAngleStats(Layout::fromDelta(LayoutKind::CrossEA, delta));
    EXPECT_LT(s.dev, 1e-9) << delta;
    EXPECT_NEAR(s.total, kFourPi, 3 * delta);
  }
}

TEST(Table1, SolidAngleImageMarksUnusedTexels) {
  const Layout l = Layout::fromDelta(LayoutKind::Cross, 0.05);
  const auto img = solidAngleImage(l);
  ASSERT_EQ(img.size(), std::size_t(l.texelCount()));
  std::int64_t used = 0;
  for (float v : img) used += !std::isnan(v);
  EXPECT_EQ(used, solidAngleStats(l).samples);
}

}  // namespace
}  // namespace occ
