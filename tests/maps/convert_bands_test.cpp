// convert() band by band (convert.hpp: ConvertBands): bit for bit the rows of the whole
// conversion for every layout, both filters, a latlong source and a cross one, bands of any
// height; and the file `occ convert` writes through writeMapInBands byte for byte the one
// writeMap writes of the whole conversion.
#include "engine/maps/convert.hpp"
#include "engine/maps/tiled_map_writer.hpp"
#include "tests/maps/maps_test_util.hpp"

#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>

namespace occ {
namespace {

// A latlong panorama with detail and a sun beyond half's range.
EnvMap source(LayoutKind kind, int width) {
  EnvMap m = test::fill(Layout::fromWidth(kind, width, kind == LayoutKind::LatLong ? 0 : 4),
                        test::detailed(0.2));
  for (std::size_t i = 0; i < m.rgb.size(); i += 1013) m.rgb[i] = 2.0e5f;
  m.meta.source = "bands test";
  return m;
}

// Rows of `bands` filled in bands of `rows`, compared with the whole map bit for bit.
void expectBandsAreWhole(const EnvMap& src, const Layout& dst, ResampleFilter f, int rows) {
  const EnvMap whole = convert(src, dst, {}, nullptr, f);
  ConvertBands bands(src, dst, f);
  EnvMap got = allocateEnvMap(dst, Fill::None);
  for (int y = 0; y < dst.height(); y += rows) {
    const int n = std::min(rows, dst.height() - y);
    bands(y, n, got.texel(0, y));
  }
  std::size_t differ = 0, first = 0;
  for (std::size_t k = 0; k < got.rgb.size(); ++k)
    if (std::memcmp(&got.rgb[k], &whole.rgb[k], sizeof(float)) != 0 && differ++ == 0) first = k;
  EXPECT_EQ(differ, 0u) << "band " << rows << ": first at texel (" << (first / 3) % dst.width()
                        << ", " << (first / 3) / dst.width() << ")";
}

TEST(ConvertBands, EveryLayoutBothFiltersBandsOfAnyHeightAreTheWholeConversion) {
  const EnvMap pano = source(LayoutKind::LatLong, 256);
  const EnvMap cross = source(LayoutKind::Cross, 200);
  for (const ResampleFilter f : kAllResampleFilters)
    for (const LayoutKind k : kAllLayouts) {
      const Layout dst = Layout::fromDelta(k, 0.03, kRenderGuard);
      SCOPED_TRACE(std::string(resampleFilterName(f)) + " to " + std::string(layoutName(k)));
      for (const int rows : {1, 7, 64, 100000}) expectBandsAreWhole(pano, dst, f, rows);
      // From a map (with a guard band of its own), and to its own texels with another band.
      expectBandsAreWhole(cross, dst, f, 16);
    }
  const EnvMap same = source(LayoutKind::Cross, 240);
  expectBandsAreWhole(same, Layout::fromWidth(LayoutKind::Cross, 240, kRenderGuard),
                      ResampleFilter::Box, 9);
}

TEST(ConvertBands, RowsOutOfOrderAreRefused) {
  const EnvMap pano = source(LayoutKind::LatLong, 64);
  const Layout dst = Layout::fromDelta(LayoutKind::Cross, 0.1, kRenderGuard);
  ConvertBands bands(pano, dst);
  TexelBuffer rows(std::size_t(dst.width()) * 3 * 8);
  EXPECT_THROW(bands(8, 8, rows.data()), std::logic_error);
  bands(0, 8, rows.data());
  EXPECT_THROW(bands(0, 8, rows.data()), std::logic_error);
}

TEST(ConvertBands, TheBandWrittenFileIsWriteMapsOfTheWholeConversion) {
  const EnvMap pano = source(LayoutKind::LatLong, 512);
  for (const PixelType type : {PixelType::Half, PixelType::Float})
    for (const LayoutKind k : {LayoutKind::Cross, LayoutKind::Cube}) {
      SCOPED_TRACE(std::string(layoutName(k)) + (type == PixelType::Half ? " half" : " float"));
      const Layout dst = Layout::fromDelta(k, 0.015, kRenderGuard);
      EnvMap whole = convert(pano, dst);
      whole.meta.pixelType = type;
      const std::string a = test::tmpPath("whole.exr"), b = test::tmpPath("bands.exr");
      writeMap(whole, a, {}, 32);
      ConvertBands bands(pano, dst);
      writeMapInBands(
          dst, whole.meta, b, [&](int y0, int rows, float* rgb) { bands(y0, rows, rgb); }, 40, {},
          32);
      EXPECT_TRUE(test::readBytes(a) == test::readBytes(b));
    }
}

// The heap in use (every arena, mmapped blocks included), bytes.
std::int64_t heapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return std::int64_t(m.uordblks) + std::int64_t(m.hblkhd);
}

// The writer holds what mapBandBytes says, not level 1 whole: a 4096-wide cross map whose level
// 1 is 31 MiB as float is written in bands of 32 rows with the heap (sampled in every band's
// fill and every progress report, through level 0 and the coarser levels read back) never
// more than mapBandBytes above where it started, which is itself below level 1 whole.
TEST(ConvertBands, TheWriterHoldsWhatMapBandBytesSaysNotLevel1Whole) {
  const Layout dst = Layout::fromWidth(LayoutKind::Cross, 4096, kRenderGuard);
  const std::int64_t level1 = levelLayouts(dst)[1].texelCount() * 12;
  const int bandRows = 32, tile = 32;
  const std::int64_t bound = mapBandBytes(dst, bandRows, tile);
  ASSERT_LT(bound, level1);
  // A sanitizer's allocator (ASan's) keeps its own books: glibc's mallinfo2 then reports nothing.
  if (heapInUse() == 0)
    GTEST_SKIP() << "mallinfo2 reports no heap in use (a sanitizer's allocator)";
  for (const PixelType type : {PixelType::Half, PixelType::Float}) {
    SCOPED_TRACE(type == PixelType::Half ? "half" : "float");
    MapMetadata meta;
    meta.pixelType = type;
    const std::string path = test::tmpPath("large.exr");
    const std::int64_t before = heapInUse();
    std::atomic<std::int64_t> most{0};
    const auto sample = [&] {
      const std::int64_t held = heapInUse() - before;
      for (std::int64_t m = most.load(); held > m && !most.compare_exchange_weak(m, held);) {
      }
    };
    int reports = 0;
    writeMapInBands(
        dst, meta, path,
        [&](int y0, int rows, float* rgb) {
          for (std::size_t k = 0; k < std::size_t(rows) * dst.width() * 3; ++k)
            rgb[k] = float((std::size_t(y0) * dst.width() * 3 + k) % 997) / 996.f;
          sample();
        },
        bandRows,
        [&](double) {
          ++reports;
          sample();
        },
        tile);
    EXPECT_GT(reports, dst.height() / bandRows);
    EXPECT_GT(most.load(), 0);
    EXPECT_LE(most.load(), bound) << "level 1 whole: " << level1;
    EXPECT_EQ(readMapHeader(path).levels, int(levelLayouts(dst).size()));
  }
}

}  // namespace
}  // namespace occ
