#include "engine/maps/tiled_map_writer.hpp"

#include "engine/io/atomic_write.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/maps/tiled_map_detail.hpp"

#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <future>
#include <optional>
#include <vector>

namespace occ {

using namespace detail;

int mapBandRows(const Layout& layout, int bandRows, int tileSize) {
  const int tiles = std::max(1, (std::max(bandRows, 1) + tileSize - 1) / tileSize);
  return int(std::min<std::int64_t>(std::int64_t(tiles) * tileSize, layout.height()));
}

int bandRowsFor(const Layout& layout, std::int64_t budget) {
  const std::int64_t bytes = std::min<std::int64_t>(budget / 16, std::int64_t(16) << 20);
  return int(
      std::clamp<std::int64_t>(bytes / (std::int64_t(layout.width()) * 12), 1, layout.height()));
}

std::int64_t mapBandBytes(const Layout& layout, int bandRows, int tileSize) {
  const std::vector<Layout> levels = levelLayouts(layout);
  const std::int64_t row = std::int64_t(layout.width()) * 12;
  const std::int64_t level1 = levels.size() > 1 ? levels[1].texelCount() * 12 : 0;
  return row * (2 * mapBandRows(layout, bandRows, tileSize) + tileSize) + level1;
}

namespace {

// Level `first` (as stored) and every coarser part of file, each nextLevel of the previous as
// stored: the next level is computed (on the cores OpenEXR's compression leaves) while this
// one's tiles are written. The same texels and tiles, in the same order, as writeCoarserLevels.
void writeLevelsFrom(Imf::MultiPartOutputFile& file, EnvMap level, int first,
                     const ProgressFn& progress, double done, double total) {
  const bool half = level.meta.pixelType == PixelType::Half;
  std::vector<Imath::half> halves;
  for (int k = first; k < file.parts(); ++k) {
    std::future<EnvMap> coarser;
    if (k + 1 < file.parts())
      coarser = std::async(std::launch::async, [&level, half] {
        EnvMap c = nextLevel(level);
        if (half) roundToHalf(c.rgb.data(), c.rgb.size());
        return c;
      });
    Imf::TiledOutputPart part(file, k);
    const int T = part.tileYSize(), w = level.width(), h = level.height();
    for (int y0 = 0; y0 < h; y0 += T) {
      const int rows = std::min(T, h - y0);
      writeTileRows(part, level.rgb.data() + std::size_t(y0) * w * 3, y0, rows, w, half, halves);
      done += double(rows) * w;
      if (progress) progress(std::min(1.0, done / total));
    }
    if (coarser.valid()) level = coarser.get();
  }
}

}  // namespace

void writeMapInBands(const Layout& layout, const MapMetadata& meta, const std::string& path,
                     const MapBandFn& fill, int bandRows, const ProgressFn& progress,
                     int tileSize) {
  if (!validTileSize(tileSize))
    throw MapError(path + ": tile size " + std::to_string(tileSize) +
                   " is not a power of two from 16 to 4096");
  if (layout.guard() != kRenderGuard)
    throw MapError(path + ": a map written in bands needs guard " + std::to_string(kRenderGuard) +
                   ", not " + std::to_string(layout.guard()));
  initExrThreads();
  const std::vector<Imf::Header> headers = levelHeaders(layout, meta, tileSize);
  const int n = int(headers.size());
  double total = 0;
  for (const Layout& l : levelLayouts(layout)) total += double(l.texelCount());
  const int w = layout.width(), h = layout.height(), band = mapBandRows(layout, bandRows, tileSize);
  const int bands = (h + band - 1) / band;
  const bool half = meta.pixelType == PixelType::Half;
  writeFileAtomically(path, [&](const std::string& tmp) {
    // The caller's exceptions pass as they are; OpenEXR's name the file.
    std::optional<Imf::MultiPartOutputFile> file;
    try {
      file.emplace(tmp.c_str(), headers.data(), n, false, Imf::globalThreadCount());
    } catch (const std::exception& e) {
      throw MapError(path + ": cannot write: " + what(e));
    }
    std::optional<NextLevelStream> next;
    if (n > 1) next.emplace(layout, half);  // level 1 held as stored
    // Two bands: the next one is filled (and rounded) on another thread while this one's level
    // 1 rows are made and its tiles compressed. Every value is filled before it is read.
    TexelBuffer buffers[2];
    for (TexelBuffer& b : buffers) resizeZeroed(b, std::size_t(band) * w * 3, Fill::None);
    auto produce = [&](int b) {
      const int y0 = b * band, rows = std::min(band, h - y0);
      float* rgb = buffers[b % 2].data();
      fill(y0, rows, rgb);
      if (half) roundToHalf(rgb, std::size_t(rows) * w * 3);
    };
    std::future<EnvMap> level1;
    std::vector<Imath::half> halves;
    {
      Imf::TiledOutputPart part(*file, 0);
      std::future<void> ahead = std::async(std::launch::async, produce, 0);
      for (int b = 0; b < bands; ++b) {
        ahead.get();  // band b, or the exception filling it
        if (b + 1 < bands) ahead = std::async(std::launch::async, produce, b + 1);
        const int y0 = b * band, rows = std::min(band, h - y0);
        const float* rgb = buffers[b % 2].data();
        if (next) next->addRows(y0, rows, rgb);
        // Level 1 is finished while the last band's tiles are compressed.
        if (next && b + 1 == bands)
          level1 = std::async(std::launch::async, [&] { return next->finish(meta); });
        try {
          writeTileRows(part, rgb, y0, rows, w, half, halves);
        } catch (const std::exception& e) {
          throw MapError(path + ": cannot write: " + what(e));
        }
        if (progress) progress(std::min(1.0, double(y0 + rows) * w / total));
      }
    }
    for (TexelBuffer& b : buffers) b = {};
    if (level1.valid()) {
      EnvMap l1 = level1.get();
      next.reset();
      try {
        writeLevelsFrom(*file, std::move(l1), 1, progress, double(layout.texelCount()), total);
      } catch (const std::exception& e) {
        throw MapError(path + ": cannot write: " + what(e));
      }
    }
    file.reset();
    checkWritten(path, tmp, n, tileSize);
  });
}

}  // namespace occ
