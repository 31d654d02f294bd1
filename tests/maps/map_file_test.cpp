// OCC map files: round trips of every layout, attributes, plain EXR input, memory budget,
// truncated and corrupt files, a write into a missing folder (the tiled side: tiled_map_test.cpp).
#include "engine/maps/map_file.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

namespace occ {
namespace {

namespace fs = std::filesystem;

using test::expectMapError;
using test::readBytes;
using test::writeBytes;

TEST(MapFile, EveryLayoutRoundTripsInFloatExactly) {
  for (LayoutKind k : kAllLayouts) {
    EnvMap m = test::fill(Layout::fromDelta(k, 0.05), test::smooth);
    m.rgb[5] = 1.0e6f;  // beyond half: float keeps it
    m.meta.pixelType = PixelType::Float;
    m.meta.source = "unit test \"source\"";
    m.meta.createdBy = "occ test";
    const std::string path = test::tmpPath(std::string(layoutName(k)) + ".exr");
    writeMap(m, path);
    // Every map file has the guard band of rendering (latlong's too: its file is not 2:1).
    const EnvMap want = k == LayoutKind::LatLong ? withGuard(m, kRenderGuard) : m;
    EXPECT_EQ(m.layout.guard(), k == LayoutKind::LatLong ? 0 : kRenderGuard);
    const MapHeader h = readMapHeader(path);
    EXPECT_TRUE(h.isOccMap);
    EXPECT_TRUE(h.tiled);
    EXPECT_EQ(h.layout, want.layout);
    EXPECT_DOUBLE_EQ(h.layout.delta(), 0.05);
    EXPECT_EQ(h.meta.pixelType, PixelType::Float);
    EXPECT_EQ(h.bytesInMemory, want.layout.texelCount() * 12);
    const EnvMap r = readMap(path);
    EXPECT_EQ(r.layout, want.layout) << layoutName(k);
    EXPECT_EQ(r.rgb, want.rgb) << layoutName(k);
    EXPECT_EQ(r.meta.source, m.meta.source);
    EXPECT_EQ(r.meta.createdBy, "occ test");
    EXPECT_EQ(r.meta.formatVersion, kMapFormatVersion);
  }
}

// Reading and writing report their progress in bands of rows: from the calling thread, never
// decreasing, ending at 1 (the first band already past 0 for a map of several bands).
TEST(MapFile, ReadAndWriteReportProgressFromTheCallingThreadEndingAtOne) {
  const EnvMap m = test::fill(Layout::fromWidth(LayoutKind::Cross, 1024, 4), test::smooth);  // 1032 x 668
  ASSERT_GT(m.height(), 2 * 256);
  const std::string path = test::tmpPath("progress.exr");
  const auto caller = std::this_thread::get_id();
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> seen;
    bool otherThread = false;
    const ProgressFn record = [&](double f) {
      otherThread |= std::this_thread::get_id() != caller;
      seen.push_back(f);
    };
    if (pass == 0) writeMap(m, path, record);
    else EXPECT_EQ(readMap(path, kDefaultMaxMapBytes, record).rgb.size(), m.rgb.size());
    ASSERT_GE(seen.size(), 3u) << (pass ? "read" : "write");
    EXPECT_FALSE(otherThread);
    EXPECT_DOUBLE_EQ(seen.back(), 1.0);
    EXPECT_GT(seen.front(), 0.0);
    for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_GE(seen[k], seen[k - 1]);
  }
}

TEST(MapFile, HalfKeepsElevenBitsAndClampsBeyondItsRange) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Cross, 0.05), test::smooth);
  m.rgb[0] = 1.0e6f;
  m.rgb[1] = -1.0e6f;
  m.meta.pixelType = PixelType::Half;
  const std::string path = test::tmpPath("half.exr");
  writeMap(m, path);
  const EnvMap r = readMap(path);
  EXPECT_EQ(r.meta.pixelType, PixelType::Half);
  EXPECT_EQ(r.rgb[0], 65504.0f);
  EXPECT_EQ(r.rgb[1], -65504.0f);
  for (std::size_t k = 2; k < m.rgb.size(); ++k)
    ASSERT_NEAR(r.rgb[k], m.rgb[k], std::abs(m.rgb[k]) * (1.0 / 2048)) << k;
}

TEST(MapFile, PlainTwoToOneExrIsALatlongMap) {
  const std::string path = test::tmpPath("plain.exr");
  const int W = 64, H = 32;
  std::vector<float> px(std::size_t(W) * H * 3);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = float(k % 97) * 0.25f;
  {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(W, H, 3, OIIO::TypeDesc::FLOAT);
    ASSERT_TRUE(out->open(path, spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
  }
  EXPECT_FALSE(isOccMapFile(path));
  const EnvMap m = readMap(path);
  EXPECT_EQ(m.layout.kind(), LayoutKind::LatLong);
  EXPECT_EQ(m.layout.guard(), 0);
  EXPECT_EQ(m.width(), W);
  EXPECT_EQ(m.height(), H);
  EXPECT_EQ(std::vector<float>(m.rgb.begin(), m.rgb.end()), px);
}

TEST(MapFile, RefusesImagesBeyondTheMemoryBudgetBeforeReading) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Cross, 0.05), test::smooth);
  const std::string path = test::tmpPath("budget.exr");
  writeMap(m, path);
  const std::int64_t need = m.layout.texelCount() * 12;
  expectMapError([&] { readMap(path, need - 1); }, path, "budget");
  EXPECT_EQ(readMap(path, need).rgb.size(), m.rgb.size());
}

TEST(MapFile, TruncatedFilesGiveAnErrorNamingTheFile) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Octahedral, 0.02), test::detailed(0.1));
  m.meta.pixelType = PixelType::Float;
  const std::string path = test::tmpPath("whole.exr");
  writeMap(m, path);
  const std::string bytes = readBytes(path);
  for (double keep : {0.0, 0.001, 0.01, 0.1, 0.5, 0.9, 0.999}) {
    const std::string cut = test::tmpPath("cut" + std::to_string(int(keep * 1000)) + ".exr");
    writeBytes(cut, bytes.substr(0, std::size_t(keep * double(bytes.size()))));
    try {
      readMap(cut);
      ADD_FAILURE() << "read a file cut to " << keep;
    } catch (const MapError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(cut + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(MapFile, CorruptFilesNeverCrash) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Cube, 0.05), test::smooth);
  const std::string path = test::tmpPath("good.exr");
  writeMap(m, path);
  const std::string bytes = readBytes(path);
  std::mt19937 rng(7);
  int errors = 0;
  for (int t = 0; t < 60; ++t) {
    std::string bad = bytes;
    // Flip bytes in the header (the first 400) or anywhere.
    const std::size_t range = t % 2 ? 400 : bad.size();
    for (int f = 0; f < 4; ++f) bad[rng() % range] = char(rng());
    const std::string p = test::tmpPath("bad" + std::to_string(t) + ".exr");
    writeBytes(p, bad);
    try {
      const EnvMap r = readMap(p);
      EXPECT_EQ(r.rgb.size(), std::size_t(r.layout.texelCount()) * 3);
    } catch (const MapError& e) {
      ++errors;
      EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u) << e.what();
    }
  }
  EXPECT_GT(errors, 10);
}

TEST(MapFile, AHugeAttributeSizeIsRefusedBeforeAllocating) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Cross, 0.1), test::smooth);
  const std::string path = test::tmpPath("attr.exr");
  writeMap(m, path);
  std::string bytes = readBytes(path);
  // The first attribute after the magic and version: name\0 type\0 size(int32).
  std::size_t p = 8;
  p = bytes.find('\0', p) + 1;
  p = bytes.find('\0', p) + 1;
  bytes[p] = '\xff';
  bytes[p + 1] = '\xff';
  bytes[p + 2] = '\xff';
  bytes[p + 3] = '\x7f';  // 2 GiB
  const std::string bad = test::tmpPath("attr-bad.exr");
  writeBytes(bad, bytes);
  expectMapError([&] { readMapHeader(bad); }, bad, "corrupt OpenEXR header");
}

TEST(MapFile, NotAnExrAndMissingFiles) {
  const std::string junk = test::tmpPath("junk.exr");
  writeBytes(junk, "this is not an image at all");
  expectMapError([&] { readMap(junk); }, junk, "not an OpenEXR file");
  const std::string missing = test::tmpPath("missing.exr");
  expectMapError([&] { readMap(missing); }, missing, "cannot be opened");
}

TEST(MapFile, AttributesThatDisagreeWithTheImageAreRefused) {
  const EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Cross, 0.05), test::smooth);
  const std::string path = test::tmpPath("guard.exr");
  writeMap(m, path);
  std::string bytes = readBytes(path);
  // occ:guard\0 int\0 size(4) value(4): claim a guard band of 5 where the image has 4.
  const std::string key = std::string("occ:guard") + '\0' + "int" + '\0';
  const std::size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(bytes[at + key.size() + 4], '\x04');
  bytes[at + key.size() + 4] = '\x05';
  const std::string bad = test::tmpPath("guard-bad.exr");
  writeBytes(bad, bytes);
  expectMapError([&] { readMapHeader(bad); }, bad, "needs");
}

TEST(AtomicWrite, WriteMapIntoAMissingDirectoryFailsCleanly) {
  const std::string path = test::tmpPath("no/such/dir/map.exr");
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Cross, 0.1), test::smooth);
  expectMapError([&] { writeMap(m, path); }, path, "does not exist");
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace occ
