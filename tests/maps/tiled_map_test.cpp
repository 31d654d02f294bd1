// Tiled multi-resolution map files (engine/maps/tiled_map.hpp): every layout through the level
// parts, tiles at the image's edge, concurrent reads, maps written before tiles (scanline) and
// plain EXRs, truncated, header-only and corrupt files, and what oiiotool sees.
#include "engine/maps/tiled_map.hpp"
#include "engine/maps/levels.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <thread>

namespace occ {
namespace {

using test::expectMapError;
using test::readBytes;
using test::tablesStart;
using test::writeBytes;

// What a half file stores of m (writeMap's rounding: clamped to half's range, then rounded).
EnvMap roundedToHalf(EnvMap m) {
  for (float& v : m.rgb) v = float(Imath::half(std::clamp(v, -65504.0f, 65504.0f)));
  return m;
}

// Every tile of a level, one after the other (tiles row by row).
std::vector<float> allTiles(const TileSource& s, int level) {
  const TileLevel& l = s.levels()[std::size_t(level)];
  const std::size_t n = std::size_t(s.tileSize()) * s.tileSize() * 4;
  std::vector<float> out(n * std::size_t(l.tilesX) * l.tilesY);
  for (int ty = 0; ty < l.tilesY; ++ty)
    for (int tx = 0; tx < l.tilesX; ++tx)
      s.readTile(level, tx, ty, out.data() + n * std::size_t(ty * l.tilesX + tx));
  return out;
}

std::int64_t tileCount(const TileSource& s) {
  std::int64_t n = 0;
  for (const TileLevel& l : s.levels()) n += std::int64_t(l.tilesX) * l.tilesY;
  return n;
}

// A map as occ wrote it before tiles: one scanline part, PIZ, the occ: attributes.
void writeScanlineMap(const EnvMap& m, const std::string& path) {
  Imf::Header h(m.width(), m.height());
  h.compression() = Imf::PIZ_COMPRESSION;
  for (const char* c : {"R", "G", "B"}) h.channels().insert(c, Imf::Channel(Imf::FLOAT));
  h.insert("occ:layout", Imf::StringAttribute(std::string(m.layout.name())));
  h.insert("occ:delta", Imf::DoubleAttribute(m.layout.delta()));
  h.insert("occ:guard", Imf::IntAttribute(m.layout.guard()));
  h.insert("occ:formatVersion", Imf::IntAttribute(1));
  h.insert("occ:source", Imf::StringAttribute("scanline test"));
  Imf::OutputFile file(path.c_str(), h);
  Imf::FrameBuffer fb;
  const char* names[3] = {"R", "G", "B"};
  char* base = const_cast<char*>(reinterpret_cast<const char*>(m.rgb.data()));
  for (int c = 0; c < 3; ++c)
    fb.insert(names[c],
              Imf::Slice(Imf::FLOAT, base + c * sizeof(float), 12, 12 * std::size_t(m.width())));
  file.setFrameBuffer(fb);
  file.writePixels(m.height());
}

// Level 0 is what was written (to half rounding), level k is nextLevel of the stored level k - 1
// (rounded to half in a half file): what a reader building levels from level 0 gets.
TEST(TiledMap, EveryLayoutRoundTripsThroughItsLevels) {
  for (LayoutKind k : kAllLayouts)
    for (PixelType type : {PixelType::Half, PixelType::Float}) {
      SCOPED_TRACE(std::string(layoutName(k)) + (type == PixelType::Half ? " half" : " float"));
      EnvMap m = test::fill(Layout::fromDelta(k, 0.02, kRenderGuard), test::detailed(0.3));
      m.meta.pixelType = type;
      m.meta.source = "levels test";
      const std::string path = test::tmpPath(std::string(layoutName(k)) + ".exr");
      writeMap(m, path, {}, 32);
      const MapHeader h = readMapHeader(path);
      const std::vector<Layout> layouts = levelLayouts(m.layout);
      ASSERT_EQ(layouts.size(), 4u);  // delta 0.02, 0.04, 0.08, 0.16
      EXPECT_TRUE(h.tiled);
      EXPECT_EQ(h.tileSize, 32);
      EXPECT_EQ(h.levels, 4);
      const auto src = openTileSource(path);
      EXPECT_EQ(src->name(), path);
      EXPECT_EQ(src->metadata().source, "levels test");
      EXPECT_EQ(src->metadata().pixelType, type);
      EXPECT_EQ(src->tileSize(), 32);
      ASSERT_EQ(src->levels().size(), layouts.size());
      EnvMap finer;
      for (std::size_t lv = 0; lv < layouts.size(); ++lv) {
        const TileLevel& t = src->levels()[lv];
        EXPECT_EQ(t.layout, layouts[lv]);
        EXPECT_EQ(t.tilesX, (layouts[lv].width() + 31) / 32);
        EXPECT_EQ(t.tilesY, (layouts[lv].height() + 31) / 32);
        const EnvMap got = readLevel(*src, int(lv));
        ASSERT_EQ(got.layout, layouts[lv]);
        EnvMap want = lv == 0 ? m : nextLevel(finer);
        if (type == PixelType::Half) want = roundedToHalf(std::move(want));
        EXPECT_EQ(got.rgb, want.rgb) << "level " << lv;
        if (lv == 0) {
          for (std::size_t i = 0; i < m.rgb.size(); ++i)
            ASSERT_NEAR(got.rgb[i], m.rgb[i], std::abs(m.rgb[i]) * (1.0 / 2048)) << i;
        }
        finer = got;
      }
      EXPECT_EQ(readMap(path).rgb, readLevel(*src, 0).rgb);
    }
}

TEST(TiledMap, TilesPastTheImageEdgeAreZeroAndAlphaIsZero) {
  const EnvMap m =
      test::fill(Layout::fromDelta(LayoutKind::Cross, 0.05, kRenderGuard), test::smooth);
  ASSERT_EQ(m.width(), 134);  // 126 + 8: tiles of 64 leave 6 columns in the third
  ASSERT_EQ(m.height(), 96);  // 2 x (40 + 8): 32 rows in the second row of tiles
  EnvMap f = m;
  f.meta.pixelType = PixelType::Float;
  const std::string path = test::tmpPath("edge.exr");
  writeMap(f, path, {}, 64);
  const auto src = openTileSource(path);
  ASSERT_EQ(src->levels()[0].tilesX, 3);
  ASSERT_EQ(src->levels()[0].tilesY, 2);
  std::vector<float> tile(64 * 64 * 4, -1.0f);
  src->readTile(0, 2, 1, tile.data());
  int inside = 0, outside = 0;
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      const float* t = tile.data() + (j * 64 + i) * 4;
      const int x = 128 + i, y = 64 + j;
      EXPECT_EQ(t[3], 0.0f);
      if (x < m.width() && y < m.height()) {
        ++inside;
        for (int c = 0; c < 3; ++c) ASSERT_EQ(t[c], m.texel(x, y)[c]) << x << ", " << y;
        ASSERT_GT(t[0], 0.0f);  // smooth is positive: a zero would be padding
      } else {
        ++outside;
        for (int c = 0; c < 3; ++c) ASSERT_EQ(t[c], 0.0f) << x << ", " << y;
      }
    }
  EXPECT_EQ(inside, 6 * 32);
  EXPECT_EQ(outside, 64 * 64 - 6 * 32);
  expectMapError([&] { src->readTile(0, 3, 0, tile.data()); }, path, "no tile (3, 0) of level 0");
  expectMapError([&] { src->readTile(9, 0, 0, tile.data()); }, path, "of level 9");
}

TEST(TiledMap, TilesReadConcurrentlyFromFourThreadsAreTheSameBytes) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Octahedral, 0.01, kRenderGuard),
                        test::detailed(0.2));
  m.meta.pixelType = PixelType::Half;
  const std::string path = test::tmpPath("threads.exr");
  writeMap(m, path, {}, 16);
  const auto src = openTileSource(path);
  std::vector<std::vector<float>> want;
  for (int lv = 0; lv < int(src->levels().size()); ++lv) want.push_back(allTiles(*src, lv));
  struct Tile {
    int level, tx, ty;
  };
  std::vector<Tile> tiles;
  for (int lv = 0; lv < int(src->levels().size()); ++lv)
    for (int ty = 0; ty < src->levels()[std::size_t(lv)].tilesY; ++ty)
      for (int tx = 0; tx < src->levels()[std::size_t(lv)].tilesX; ++tx)
        tiles.push_back({lv, tx, ty});
  ASSERT_GT(tiles.size(), 1000u);
  std::atomic<int> reads{0}, differ{0}, errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      std::vector<Tile> order = tiles;
      std::shuffle(order.begin(), order.end(), std::mt19937(unsigned(t)));
      std::vector<float> buf(16 * 16 * 4);
      for (int pass = 0; pass < 2; ++pass)
        for (const Tile& x : order) {
          try {
            src->readTile(x.level, x.tx, x.ty, buf.data());
          } catch (const std::exception&) {
            ++errors;
          }
          const auto& lv = src->levels()[std::size_t(x.level)];
          const float* w =
              want[std::size_t(x.level)].data() + buf.size() * std::size_t(x.ty * lv.tilesX + x.tx);
          if (std::memcmp(buf.data(), w, buf.size() * sizeof(float)) != 0) ++differ;
          ++reads;
        }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(reads.load(), int(tiles.size()) * 8);
  EXPECT_EQ(errors.load(), 0);
  EXPECT_EQ(differ.load(), 0);
}

// A map of any size opens: the budget is for whole reads only.
TEST(TiledMap, OpeningATiledMapReadsNoTexelsAndNeedsNoBudget) {
  const EnvMap m =
      test::fill(Layout::fromDelta(LayoutKind::Cube, 0.02, kRenderGuard), test::smooth);
  const std::string path = test::tmpPath("budget.exr");
  writeMap(m, path);
  const auto src = openTileSource(path, 1);
  EXPECT_EQ(src->levels()[0].layout, m.layout);
  expectMapError([&] { readMap(path, 1); }, path, "more than the budget");
}

TEST(TiledMap, ScanlineMapsAndPlainExrsAreServedFromMemory) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Clover, 0.03, 2), test::smooth);
  m.meta.pixelType = PixelType::Float;
  const std::string path = test::tmpPath("scanline.exr");
  writeScanlineMap(m, path);
  const MapHeader h = readMapHeader(path);
  EXPECT_FALSE(h.tiled);
  EXPECT_EQ(h.tileSize, 0);
  EXPECT_EQ(h.levels, 1);
  EXPECT_EQ(readMap(path).rgb, m.rgb);  // as stored, guard 2
  const auto src = openTileSource(path);
  EXPECT_EQ(src->name(), path);
  EXPECT_EQ(src->metadata().source, "scanline test");
  EXPECT_EQ(src->tileSize(), kDefaultTileSize);
  const EnvMap g = withGuard(m, kRenderGuard);
  ASSERT_EQ(src->levels().size(), levelLayouts(g.layout).size());
  EXPECT_EQ(readLevel(*src, 0).rgb, g.rgb);
  EXPECT_EQ(readLevel(*src, 1).rgb, nextLevel(g).rgb);

  const std::string plain = test::tmpPath("plain.exr");
  std::vector<float> px(64 * 32 * 3);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = float(k % 89) * 0.125f;
  test::writeImage(plain, 64, 32, 3, OIIO::TypeDesc::FLOAT, px);
  const auto p = openTileSource(plain);
  EXPECT_EQ(p->name(), plain);
  EXPECT_EQ(p->levels()[0].layout, Layout::fromWidth(LayoutKind::LatLong, 64, kRenderGuard));
}

TEST(TiledMap, WritingRefusesTileSizesThatAreNotAPowerOfTwoFrom16To4096) {
  const EnvMap m =
      test::fill(Layout::fromDelta(LayoutKind::Cross, 0.1, kRenderGuard), test::smooth);
  const std::string path = test::tmpPath("tile.exr");
  for (int t : {0, 8, 24, 100, 8192})
    expectMapError([&] { writeMap(m, path, {}, t); }, path, "tile size");
  EXPECT_FALSE(std::filesystem::exists(path));
  for (int t : {16, 4096}) {
    writeMap(m, path, {}, t);
    EXPECT_EQ(readMapHeader(path).tileSize, t);
  }
}

// Truncated anywhere after the headers, the tables zeroed (a writer that died: a header-only
// file) or cut before them: refused at open, naming the file.
TEST(TiledMap, TruncatedAndHeaderOnlyFilesAreRefusedAtOpen) {
  EnvMap m =
      test::fill(Layout::fromDelta(LayoutKind::Cross, 0.02, kRenderGuard), test::detailed(0.2));
  const std::string path = test::tmpPath("whole.exr");
  writeMap(m, path, {}, 32);
  const std::string bytes = readBytes(path);
  const std::int64_t tables = tablesStart(path);
  const std::int64_t tiles = tileCount(*openTileSource(path));
  const std::size_t firstChunk = std::size_t(tables + 8 * tiles);
  ASSERT_LT(firstChunk, bytes.size());
  struct Case {
    std::string name, bytes, what;
  };
  std::vector<Case> cases = {
      {"headers.exr", bytes.substr(0, std::size_t(tables)), "offset table"},
      {"zeroed.exr",
       bytes.substr(0, std::size_t(tables)) + std::string(std::size_t(8 * tiles), '\0'),
       "never written"},
      {"tables.exr", bytes.substr(0, firstChunk), "truncated"},
      {"half.exr", bytes.substr(0, bytes.size() / 2), "truncated"},
      {"most.exr", bytes.substr(0, bytes.size() - 100), "truncated"},
      {"all-but-one.exr", bytes.substr(0, bytes.size() - 1),
       "truncated OpenEXR file (its last tile ends"},
  };
  for (const Case& c : cases) {
    const std::string p = test::tmpPath(c.name);
    writeBytes(p, c.bytes);
    expectMapError([&] { openTileSource(p); }, p, c.what);
    expectMapError([&] { readMap(p); }, p, c.what);
  }
}

// A tile whose data is corrupt fails alone, naming the file and the tile; the others still read.
TEST(TiledMap, ACorruptTileIsAnErrorNamingTheFileAndTheTile) {
  EnvMap m =
      test::fill(Layout::fromDelta(LayoutKind::Cross, 0.02, kRenderGuard), test::detailed(0.2));
  const std::string path = test::tmpPath("good.exr");
  writeMap(m, path, {}, 32);
  std::string bytes = readBytes(path);
  const auto good = openTileSource(path);
  const std::size_t first = std::size_t(tablesStart(path) + 8 * tileCount(*good));
  // The first chunk is level 0's tile (0, 0): part, x, y, level x, level y, data size.
  std::int32_t head[6];
  std::memcpy(head, bytes.data() + first, sizeof head);
  ASSERT_EQ(head[0], 0);
  ASSERT_EQ(head[1], 0);
  ASSERT_EQ(head[2], 0);
  const std::int32_t huge = 0x7ffffff0;
  std::memcpy(bytes.data() + first + 20, &huge, 4);
  const std::string bad = test::tmpPath("bad-tile.exr");
  writeBytes(bad, bytes);
  const auto src = openTileSource(bad);
  std::vector<float> tile(32 * 32 * 4), want(tile.size());
  expectMapError([&] { src->readTile(0, 0, 0, tile.data()); }, bad,
                 "cannot read tile (0, 0) of level 0");
  src->readTile(0, 1, 0, tile.data());
  good->readTile(0, 1, 0, want.data());
  EXPECT_EQ(tile, want);
  expectMapError([&] { readMap(bad); }, bad, "tile (0, 0) of level 0");

  // Garbage over the tile data: every outcome is a tile read or a MapError naming the file.
  const std::string original = readBytes(path);
  std::mt19937 rng(11);
  int failed = 0;
  for (int t = 0; t < 20; ++t) {
    std::string b = original;
    for (int f = 0; f < 16; ++f) b[first + rng() % (b.size() - first)] = char(rng());
    const std::string p = test::tmpPath("garbage" + std::to_string(t) + ".exr");
    writeBytes(p, b);
    try {
      const auto s = openTileSource(p);
      for (int lv = 0; lv < int(s->levels().size()); ++lv) (void)allTiles(*s, lv);
    } catch (const MapError& e) {
      ++failed;
      EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u) << e.what();
    }
  }
  EXPECT_GT(failed, 5);
}

// A standard file: oiiotool (OpenImageIO's tool, installed by tools/setup.sh) lists every part.
TEST(TiledMap, OiiotoolShowsEveryLevel) {
  if (std::system("command -v oiiotool >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "oiiotool is not installed";
  const EnvMap m =
      test::fill(Layout::fromDelta(LayoutKind::Cross, 0.02, kRenderGuard), test::smooth);
  const std::string path = test::tmpPath("oiio.exr"), out = test::tmpPath("oiio.txt");
  writeMap(m, path, {}, 32);
  ASSERT_EQ(std::system(("oiiotool --info -v '" + path + "' >'" + out + "' 2>&1").c_str()), 0)
      << readBytes(out);
  const std::string info = readBytes(out);
  std::string sizes;
  for (const Layout& l : levelLayouts(m.layout))
    sizes += (sizes.empty() ? "" : ", ") + std::to_string(l.width()) + "x" +
             std::to_string(l.height()) + " [h,h,h]";
  EXPECT_NE(info.find("4 subimages: " + sizes), std::string::npos) << info;
  EXPECT_NE(info.find("tile size: 32 x 32"), std::string::npos) << info;
  EXPECT_NE(info.find("occ:levels: 4"), std::string::npos) << info;
  EXPECT_NE(info.find("occ:layout: \"cross\""), std::string::npos) << info;
}

// The single-tile read and decode time (tools/bench_tiles.sh runs it on real-size maps): OCC_TILE_
// BENCH_MAP names a tiled map; 2000 tiles of level 0 at random (seeded), one thread, the page
// cache warm (every tile read once first). Prints the median and the 90th percentile.
TEST(TiledMapBench, DISABLED_SingleTileReadTime) {
  const char* path = std::getenv("OCC_TILE_BENCH_MAP");
  if (!path) GTEST_SKIP() << "OCC_TILE_BENCH_MAP is not set";
  const auto src = openTileSource(path);
  const TileLevel& l = src->levels()[0];
  const int T = src->tileSize();
  std::vector<float> tile(std::size_t(T) * T * 4);
  for (int ty = 0; ty < l.tilesY; ++ty)
    for (int tx = 0; tx < l.tilesX; ++tx) src->readTile(0, tx, ty, tile.data());
  std::mt19937 rng(5);
  std::vector<double> us;
  double sum = 0;
  for (int k = 0; k < 2000; ++k) {
    const int tx = int(rng() % unsigned(l.tilesX)), ty = int(rng() % unsigned(l.tilesY));
    const auto t0 = std::chrono::steady_clock::now();
    src->readTile(0, tx, ty, tile.data());
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    sum += double(tile[std::size_t(T) * 2 + 1]);
  }
  std::sort(us.begin(), us.end());
  std::printf(
      "tile %d: median %.1f us, p90 %.1f us per tile (%d x %d tiles in level 0; checksum %g)\n", T,
      us[us.size() / 2], us[us.size() * 9 / 10], l.tilesX, l.tilesY, sum);
  EXPECT_EQ(us.size(), 2000u);
}

}  // namespace
}  // namespace occ
