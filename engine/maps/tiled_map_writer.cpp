#include "engine/maps/tiled_map_writer.hpp"

#include "engine/io/atomic_write.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/maps/tiled_map_detail.hpp"

#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <optional>
#include <vector>

namespace occ {

using namespace detail;

int mapBandRows(const Layout& layout, int bandRows, int tileSize) {
  const int tiles = std::max(1, (std::max(bandRows, 1) + tileSize - 1) / tileSize);
  return int(std::min<std::int64_t>(std::int64_t(tiles) * tileSize, layout.height()));
}

int bandRowsFor(const Layout& layout, std::int64_t budget) {
  const std::int64_t bytes = std::min<std::int64_t>(budget / 8, std::int64_t(32) << 20);
  return int(
      std::clamp<std::int64_t>(bytes / (std::int64_t(layout.width()) * 12), 1, layout.height()));
}

std::int64_t mapBandBytes(const Layout& layout, int bandRows, int tileSize) {
  const std::vector<Layout> levels = levelLayouts(layout);
  const std::int64_t row = std::int64_t(layout.width()) * 12;
  const std::int64_t level1 = levels.size() > 1 ? levels[1].texelCount() * 12 : 0;
  return row * (mapBandRows(layout, bandRows, tileSize) + tileSize) + level1;
}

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
    if (n > 1) next.emplace(layout, half);       // level 1 held as stored
    TexelBuffer rgb(std::size_t(band) * w * 3);  // every value filled before it is read
    std::vector<Imath::half> halves;
    {
      Imf::TiledOutputPart part(*file, 0);
      for (int y0 = 0; y0 < h; y0 += band) {
        const int rows = std::min(band, h - y0);
        fill(y0, rows, rgb.data());
        const std::size_t count = std::size_t(rows) * w * 3;
        if (half) roundToHalf(rgb.data(), count);
        if (next) next->addRows(y0, rows, rgb.data());
        try {
          writeTileRows(part, rgb.data(), y0, rows, w, half, halves);
        } catch (const std::exception& e) {
          throw MapError(path + ": cannot write: " + what(e));
        }
        if (progress) progress(std::min(1.0, double(y0 + rows) * w / total));
      }
    }
    rgb = {};
    if (next) {
      EnvMap level1 = next->finish(meta);
      next.reset();
      try {
        writeCoarserLevels(*file, std::move(level1), 1, progress, double(layout.texelCount()),
                           total);
      } catch (const std::exception& e) {
        throw MapError(path + ": cannot write: " + what(e));
      }
    }
    file.reset();
    checkWritten(path, tmp, n, tileSize);
  });
}

}  // namespace occ
