// The band writer: the same file, byte for byte, as writeMap of the whole map, for every layout,
// half and float, and band heights from one row of tiles to the whole map; NextLevelStream
// bit for bit nextLevel; a failing band leaves the previous file.
#include "engine/maps/tiled_map_writer.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "maps_test_util.hpp"

#include <Imath/half.h>
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

namespace occ {
namespace {

// A map with detail, and for float a sun beyond half's range (clamped when written as half).
EnvMap testMap(LayoutKind k, double delta, PixelType type) {
  EnvMap m = test::fill(Layout::fromDelta(k, delta, kRenderGuard), test::detailed(0.25));
  for (std::size_t i = 0; i < m.rgb.size(); i += 997) m.rgb[i] = 1.0e5f;
  m.meta.pixelType = type;
  m.meta.source = "band test";
  return m;
}

MapBandFn bandsOf(const EnvMap& m, int* calls = nullptr) {
  return [&m, calls](int y0, int rows, float* rgb) {
    if (calls) ++*calls;
    std::memcpy(rgb, m.texel(0, y0), std::size_t(rows) * m.width() * 3 * sizeof(float));
  };
}

TEST(TiledMapWriter, EveryLayoutHalfAndFloatIsWriteMapsFileByteForByte) {
  for (LayoutKind k : kAllLayouts)
    for (PixelType type : {PixelType::Half, PixelType::Float}) {
      SCOPED_TRACE(std::string(layoutName(k)) + (type == PixelType::Half ? " half" : " float"));
      const EnvMap m = testMap(k, 0.02, type);
      ASSERT_EQ(levelLayouts(m.layout).size(), 4u);
      const std::string whole = test::tmpPath("whole.exr"), banded = test::tmpPath("banded.exr");
      writeMap(m, whole, {}, 16);
      const std::string expected = test::readBytes(whole);
      ASSERT_GT(expected.size(), 1000u);
      // One row of tiles, three (a band ending inside a part), and more than the map.
      for (int band : {16, 48, 100000}) {
        SCOPED_TRACE("band " + std::to_string(band));
        int calls = 0;
        double last = 0;
        writeMapInBands(
            m.layout, m.meta, banded, bandsOf(m, &calls), band, [&](double f) { last = f; }, 16);
        const int rows = mapBandRows(m.layout, band, 16);
        EXPECT_EQ(calls, (m.height() + rows - 1) / rows);
        EXPECT_EQ(last, 1.0);
        EXPECT_TRUE(test::readBytes(banded) == expected);
      }
    }
}

TEST(TiledMapWriter, BandRowsAreWholeRowsOfTiles) {
  const Layout l = Layout::fromDelta(LayoutKind::Cross, 0.02, kRenderGuard);
  EXPECT_EQ(mapBandRows(l, 1, 64), 64);
  EXPECT_EQ(mapBandRows(l, 65, 64), 128);
  EXPECT_EQ(mapBandRows(l, 1 << 30, 64), l.height());
}

TEST(TiledMapWriter, NextLevelStreamIsNextLevelBitForBitInBandsOfAnyHeight) {
  for (LayoutKind k : kAllLayouts) {
    SCOPED_TRACE(layoutName(k));
    const EnvMap m = testMap(k, 0.015, PixelType::Float);
    const EnvMap expected = nextLevel(m);
    for (int band : {1, 2, 7, 33}) {
      NextLevelStream s(m.layout);
      for (int y = 0; y < m.height(); y += band)
        s.addRows(y, std::min(band, m.height() - y), m.texel(0, y));
      const EnvMap got = s.finish(m.meta);
      ASSERT_EQ(got.layout, expected.layout);
      EXPECT_EQ(std::memcmp(got.rgb.data(), expected.rgb.data(), got.rgb.size() * sizeof(float)), 0)
          << "band " << band;
    }
  }
}

// Handing the coarser rows over as they are made (to the writer's scratch file) and filling
// the exact texels in afterwards is finish's level bit for bit, half and float; each row is
// handed over once, in order.
TEST(TiledMapWriter, NextLevelStreamHandsItsRowsOverInOrderAndFinishesIntoThem) {
  for (LayoutKind k : kAllLayouts)
    for (const bool half : {false, true}) {
      SCOPED_TRACE(std::string(layoutName(k)) + (half ? " half" : " float"));
      const EnvMap m = testMap(k, 0.015, PixelType::Float);
      NextLevelStream whole(m.layout, half);
      EnvMap got = allocateEnvMap(Layout::fromDelta(k, m.layout.delta() * 2, m.layout.guard()));
      const std::size_t w3 = std::size_t(got.width()) * 3;
      int next = 0;
      NextLevelStream s(m.layout, half, [&](int y0, int rows, const void* texels) {
        EXPECT_EQ(y0, next);
        next = y0 + rows;
        for (std::size_t i = 0; i < std::size_t(rows) * w3; ++i)
          got.rgb[std::size_t(y0) * w3 + i] =
              half ? float(static_cast<const Imath::half*>(texels)[i])
                   : static_cast<const float*>(texels)[i];
      });
      for (int y = 0; y < m.height(); y += 7) {
        const int rows = std::min(7, m.height() - y);
        whole.addRows(y, rows, m.texel(0, y));
        s.addRows(y, rows, m.texel(0, y));
      }
      EXPECT_EQ(next, got.height());
      EXPECT_THROW(s.finish(m.meta), std::logic_error);
      s.finishInto(got);
      const EnvMap expected = whole.finish(m.meta);
      ASSERT_EQ(got.layout, expected.layout);
      EXPECT_EQ(std::memcmp(got.rgb.data(), expected.rgb.data(), got.rgb.size() * sizeof(float)),
                0);
    }
}

TEST(TiledMapWriter, RowsOutOfOrderAndAnEarlyFinishAreRefused) {
  const EnvMap m = testMap(LayoutKind::Cube, 0.05, PixelType::Float);
  NextLevelStream s(m.layout);
  EXPECT_THROW(s.addRows(1, 1, m.texel(0, 1)), std::logic_error);
  s.addRows(0, 2, m.texel(0, 0));
  EXPECT_THROW(s.finish(m.meta), std::logic_error);
}

TEST(TiledMapWriter, AFailingBandLeavesThePreviousMapByteForByte) {
  const EnvMap m = testMap(LayoutKind::Cross, 0.02, PixelType::Half);
  const std::string path = test::tmpPath("map.exr");
  writeMap(m, path, {}, 16);
  const std::string before = test::readBytes(path);
  const MapBandFn failing = [&](int y0, int rows, float* rgb) {
    if (y0 >= 32) throw std::runtime_error("the renderer stopped");
    bandsOf(m)(y0, rows, rgb);
  };
  EXPECT_THROW(writeMapInBands(m.layout, m.meta, path, failing, 16, {}, 16), std::runtime_error);
  EXPECT_TRUE(test::readBytes(path) == before);
  std::size_t files = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporary file left
}

TEST(TiledMapWriter, AnotherGuardOrABadTileSizeIsRefused) {
  const std::string path = test::tmpPath("map.exr");
  const MapBandFn none = [](int, int, float*) {};
  EXPECT_THROW(writeMapInBands(Layout::fromDelta(LayoutKind::Cross, 0.05, 2), {}, path, none, 64),
               MapError);
  EXPECT_THROW(writeMapInBands(Layout::fromDelta(LayoutKind::Cross, 0.05, kRenderGuard), {}, path,
                               none, 64, {}, 24),
               MapError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace occ
