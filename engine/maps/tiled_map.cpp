#include "engine/maps/tiled_map.hpp"

#include "engine/maps/tiled_map_detail.hpp"

#include "engine/io/atomic_write.hpp"
#include "engine/maps/convert.hpp"
#include "engine/maps/levels.hpp"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTiledInputPart.h>
#include <OpenEXR/ImfTiledOutputPart.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <OpenEXR/ImfVersion.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <vector>

namespace occ {

using namespace detail;

bool validTileSize(int t) {
  return t >= 16 && t <= 4096 && (t & (t - 1)) == 0;
}

namespace {
std::string tileName(int level, int tx, int ty) {
  return "tile (" + std::to_string(tx) + ", " + std::to_string(ty) + ") of level " +
         std::to_string(level);
}

// ---- Reading --------------------------------------------------------------------------------

// The chunk offset tables follow the header list: per part, one 64-bit file offset per tile.
// Every offset must point inside the file (a writer that died leaves zeros: a header-only file),
// and the chunk at the largest offset (the last written) must end inside it (a truncated file).
// OpenEXR itself would only fail on the first read of a missing tile.
void checkTileTables(const std::string& path, const std::vector<TileLevel>& levels) {
  std::int64_t size = 0, tablesEnd = 0;
  bool multipart = false;
  {
    Imf::StdIFStream is(path.c_str());
    char b[8];
    is.read(b, 8);
    int version = int(littleEndian32(b + 4));
    multipart = Imf::isMultiPart(version);
    // A map of one level is a single-part file: one header, no empty one after it.
    for (bool more = true; more;) {
      Imf::Header h;
      h.readFrom(is, version);
      more = multipart && !h.readsNothing();
    }
    tablesEnd = std::int64_t(is.tellg());
    std::error_code ec;
    size = std::int64_t(std::filesystem::file_size(path, ec));
    if (ec) throw MapError(path + ": cannot be opened for reading");
  }
  std::ifstream in(path, std::ios::binary);
  in.seekg(tablesEnd);
  std::int64_t tiles = 0;
  for (const TileLevel& l : levels) tiles += std::int64_t(l.tilesX) * l.tilesY;
  const std::int64_t firstChunk = tablesEnd + 8 * tiles;
  // A chunk starts with the part (multi-part files only), tile x, y, level x, y and the data's
  // size, int32 each.
  const std::int64_t chunkHeader = multipart ? 24 : 20;
  std::int64_t last = -1;
  std::vector<unsigned char> table;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    table.resize(std::size_t(levels[k].tilesX) * levels[k].tilesY * 8);
    if (!in.read(reinterpret_cast<char*>(table.data()), std::streamsize(table.size())))
      throw MapError(path + ": truncated OpenEXR file (in the tile offset table of level " +
                     std::to_string(k) + ")");
    for (std::size_t t = 0; t < table.size(); t += 8) {
      std::uint64_t v = 0;
      for (int i = 7; i >= 0; --i) v = v << 8 | table[t + std::size_t(i)];
      const auto off = std::int64_t(v);
      if (v == 0)
        throw MapError(path + ": truncated OpenEXR file (level " + std::to_string(k) +
                       " has tiles that were never written: a header-only or unfinished file)");
      if (v > std::uint64_t(size) || off < firstChunk || off + chunkHeader > size)
        throw MapError(path + ": truncated or corrupt OpenEXR file (a tile of level " +
                       std::to_string(k) + " at byte " + std::to_string(v) + " of a file of " +
                       std::to_string(size) + ")");
      last = std::max(last, off);
    }
  }
  char c[24];
  in.seekg(last);
  if (!in.read(c, chunkHeader))
    throw MapError(path + ": truncated OpenEXR file (in its last tile)");
  const std::int64_t data = std::int32_t(littleEndian32(c + chunkHeader - 4));
  if (data <= 0 || last + chunkHeader + data > size)
    throw MapError(path + ": truncated OpenEXR file (its last tile ends at byte " +
                   std::to_string(last + chunkHeader + data) + " of a file of " +
                   std::to_string(size) + ")");
}

// A tiled map file. OpenEXR reads a tile into the frame buffer last set on the part, under the
// file's stream lock for the whole read and decode: one file object shared by threads would need
// a lock around both and would decode one tile at a time. So each concurrent readTile takes a
// reader (a MultiPartInputFile and its parts) from a pool, opening another when all are busy:
// the pool grows to the number of threads that ever read at once.
class TiledFileSource final : public TileSource {
 public:
  TiledFileSource(const std::string& path, const MapHeader& h)
      : path_(path), meta_(h.meta), tile_(h.tileSize) {
    for (const Layout& l : levelLayouts(h.layout)) levels_.push_back(tileLevel(l, tile_));
    checkTileTables(path_, levels_);
    release(openReader());  // what OpenEXR refuses is refused now, not at the first tile
  }

  const std::string& name() const override { return path_; }
  const MapMetadata& metadata() const override { return meta_; }
  int tileSize() const override { return tile_; }
  const std::vector<TileLevel>& levels() const override { return levels_; }

  void readTile(int level, int tx, int ty, float* out) const override {
    if (level < 0 || level >= int(levels_.size()) || tx < 0 || ty < 0 ||
        tx >= levels_[std::size_t(level)].tilesX || ty >= levels_[std::size_t(level)].tilesY)
      throw MapError(path_ + ": no " + tileName(level, tx, ty) + " in a map of " +
                     std::to_string(levels_.size()) + " levels");
    std::unique_ptr<Reader> r = acquire();
    const std::size_t T = std::size_t(tile_);
    std::memset(out, 0, T * T * 4 * sizeof(float));  // past the image's edge, and alpha
    try {
      // Tile coordinates: texel (x, y) of the tile at out + ((y - y0) T + (x - x0)) 4 floats.
      Imf::FrameBuffer fb;
      char* base = reinterpret_cast<char*>(out);
      const std::size_t xs = 4 * sizeof(float), ys = xs * T;
      const char* names[3] = {"R", "G", "B"};
      for (int c = 0; c < 3; ++c)
        fb.insert(names[c],
                  Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys, 1, 1, 0.0, true, true));
      Imf::TiledInputPart& part = r->parts[std::size_t(level)];
      part.setFrameBuffer(fb);
      part.readTile(tx, ty);
    } catch (const std::exception& e) {
      // The reader is dropped: OpenEXR's state after a failed read is not worth trusting.
      throw MapError(path_ + ": cannot read " + tileName(level, tx, ty) +
                     " (truncated or corrupt file): " + what(e));
    }
    release(std::move(r));
  }

 private:
  struct Reader {
    std::unique_ptr<Imf::MultiPartInputFile> file;
    std::vector<Imf::TiledInputPart> parts;
  };

  std::unique_ptr<Reader> openReader() const {
    try {
      auto r = std::make_unique<Reader>();
      // No threads of its own (one tile a call) and no reconstruction of broken offset tables
      // (checkTileTables refused those).
      r->file = std::make_unique<Imf::MultiPartInputFile>(path_.c_str(), 0, false);
      if (r->file->parts() != int(levels_.size())) throw MapError(path_ + ": changed while open");
      for (int k = 0; k < int(levels_.size()); ++k) r->parts.emplace_back(*r->file, k);
      return r;
    } catch (const MapError&) {
      throw;
    } catch (const std::exception& e) {
      throw MapError(path_ + ": cannot open the tiled map: " + what(e));
    }
  }

  std::unique_ptr<Reader> acquire() const {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        std::unique_ptr<Reader> r = std::move(free_.back());
        free_.pop_back();
        return r;
      }
    }
    return openReader();
  }

  void release(std::unique_ptr<Reader> r) const {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(r));
  }

  std::string path_;
  MapMetadata meta_;
  int tile_;
  std::vector<TileLevel> levels_;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<Reader>> free_;
};

// A source in memory under the file's name (for messages).
class NamedSource final : public TileSource {
 public:
  NamedSource(std::string name, std::shared_ptr<const TileSource> inner)
      : name_(std::move(name)), inner_(std::move(inner)) {}
  const std::string& name() const override { return name_; }
  const MapMetadata& metadata() const override { return inner_->metadata(); }
  int tileSize() const override { return inner_->tileSize(); }
  const std::vector<TileLevel>& levels() const override { return inner_->levels(); }
  void readTile(int level, int tx, int ty, float* out) const override {
    inner_->readTile(level, tx, ty, out);
  }

 private:
  std::string name_;
  std::shared_ptr<const TileSource> inner_;
};

// ---- Writing --------------------------------------------------------------------------------

}  // namespace

void detail::roundToHalf(float* p, std::size_t n) {
  // From every core (130 M values of an 8192-wide map took 0.6 s in one thread).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, std::size_t(1) << 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t k = r.begin(); k != r.end(); ++k)
                        p[k] = float(Imath::half(std::clamp(p[k], -65504.0f, 65504.0f)));
                    });
}

namespace {

Imf::Header levelHeader(const Layout& base, const Layout& l, const MapMetadata& meta, int level,
                        int levels, int tileSize) {
  // Every part shares part 0's display window (OpenEXR requires it of multi-part files); each
  // has its own data window, the level's image.
  const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(base.width() - 1, base.height() - 1));
  const Imath::Box2i data(Imath::V2i(0, 0), Imath::V2i(l.width() - 1, l.height() - 1));
  Imf::Header h(display, data);
  h.setName("level" + std::to_string(level));
  h.setType(Imf::TILEDIMAGE);
  h.setTileDescription(
      Imf::TileDescription(unsigned(tileSize), unsigned(tileSize), Imf::ONE_LEVEL));
  // ZIP, not the PIZ of scanline maps: PIZ's Huffman coder sets up tables of 65537 entries for
  // every chunk, which on 64 x 64 tiles cost more than the coding (an 8192-wide panorama's cross
  // map: 23.5 s to write with PIZ, 16.5 s with ZIP, 151 and 153 MiB; with 1 % noise added 33.4 and
  // 27.7 s, 230 and 219 MiB; docs/map-format.md).
  h.compression() = Imf::ZIP_COMPRESSION;
  // zlib's fastest level: 14-19 % off a real-size conversion for files 6 % larger than at
  // OpenEXR's default 4; tiles inflate as fast (docs/measurements.md, "Compression of the tiles").
  h.zipCompressionLevel() = 1;
  const Imf::PixelType type = meta.pixelType == PixelType::Half ? Imf::HALF : Imf::FLOAT;
  for (const char* c : {"R", "G", "B"}) h.channels().insert(c, Imf::Channel(type));
  h.insert(kAttrLayout, Imf::StringAttribute(std::string(l.name())));
  h.insert(kAttrDelta, Imf::DoubleAttribute(l.delta()));
  h.insert(kAttrGuard, Imf::IntAttribute(l.guard()));
  h.insert(kAttrVersion, Imf::IntAttribute(kMapFormatVersion));
  h.insert(kAttrSource, Imf::StringAttribute(meta.source));
  h.insert(kAttrCreatedBy, Imf::StringAttribute(meta.createdBy));
  if (meta.headingDeg) h.insert(kAttrHeading, Imf::DoubleAttribute(*meta.headingDeg));
  if (meta.horizonPitchDeg != 0.0 || meta.horizonRollDeg != 0.0) {
    h.insert(kAttrHorizonPitch, Imf::DoubleAttribute(meta.horizonPitchDeg));
    h.insert(kAttrHorizonRoll, Imf::DoubleAttribute(meta.horizonRollDeg));
  }
  if (meta.covered) {
    const MapMetadata::Covered& c = *meta.covered;
    h.insert(kAttrCoveredYaw, Imf::V2dAttribute(Imath::V2d(c.yawFrom, c.yawTo)));
    h.insert(kAttrCoveredPitch, Imf::V2dAttribute(Imath::V2d(c.pitchFrom, c.pitchTo)));
  }
  h.insert(kAttrLevel, Imf::IntAttribute(level));
  if (level == 0) h.insert(kAttrLevels, Imf::IntAttribute(levels));
  return h;
}

}  // namespace

namespace {

// Rows y0 .. y0 + n - 1 (one row of tiles) of a part from px (3 values of `type` a texel).
void writeTileRow(Imf::TiledOutputPart& part, const char* px, Imf::PixelType type, int y0, int n,
                  int w) {
  const std::size_t xs = 3 * (type == Imf::HALF ? sizeof(Imath::half) : sizeof(float));
  Imf::FrameBuffer fb;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c)
    fb.insert(names[c], Imf::Slice::Make(type, px + c * (xs / 3), Imath::V2i(0, y0), w, n, xs,
                                         xs * std::size_t(w)));
  part.setFrameBuffer(fb);
  const int ty = y0 / part.tileYSize();
  part.writeTiles(0, part.numXTiles(0) - 1, ty, ty);  // compressed on OpenEXR's threads
}

}  // namespace

void detail::writeTileRows(Imf::TiledOutputPart& part, const float* src, int y0, int rows, int w,
                           bool half, std::vector<Imath::half>& halves) {
  const int T = part.tileYSize();
  for (int r0 = 0; r0 < rows; r0 += T) {
    // OpenEXR writes a channel from a slice of its own type: half maps go through a row of tiles
    // converted to half (exactly: the texels are rounded already).
    const int n = std::min(T, rows - r0);
    const float* p = src + std::size_t(r0) * w * 3;
    const std::size_t count = std::size_t(n) * w * 3;
    if (!half) {
      writeTileRow(part, reinterpret_cast<const char*>(p), Imf::FLOAT, y0 + r0, n, w);
      continue;
    }
    halves.resize(count);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, std::size_t(1) << 15),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i)
                          halves[i] = Imath::half(p[i]);
                      });
    writeTileRow(part, reinterpret_cast<const char*>(halves.data()), Imf::HALF, y0 + r0, n, w);
  }
}

void detail::writeTileRows(Imf::TiledOutputPart& part, const Imath::half* src, int y0, int rows,
                           int w) {
  const int T = part.tileYSize();
  for (int r0 = 0; r0 < rows; r0 += T)
    writeTileRow(part, reinterpret_cast<const char*>(src + std::size_t(r0) * w * 3), Imf::HALF,
                 y0 + r0, std::min(T, rows - r0), w);
}

void detail::roundToHalf(float* p, Imath::half* halves, std::size_t n) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, std::size_t(1) << 16),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t k = r.begin(); k != r.end(); ++k) {
                        const Imath::half h(std::clamp(p[k], -65504.0f, 65504.0f));
                        halves[k] = h;
                        p[k] = float(h);
                      }
                    });
}

void detail::checkWritten(const std::string& path, const std::string& tmp, int levels,
                          int tileSize) {
  // OpenEXR writes the tile offset tables when the file closes and cannot report a failure
  // there (a full disk): read them back before the file replaces the target.
  try {
    const MapHeader h = readMapHeader(tmp);
    if (!h.tiled || h.levels != levels || h.tileSize != tileSize)
      throw MapError(tmp + ": not the tiled map written");
    std::vector<TileLevel> grid;
    for (const Layout& l : levelLayouts(h.layout)) grid.push_back(tileLevel(l, h.tileSize));
    checkTileTables(tmp, grid);
  } catch (const std::exception& e) {
    throw MapError(path + ": the written file does not read back: " + what(e));
  }
}

std::vector<Imf::Header> detail::levelHeaders(const Layout& base, const MapMetadata& meta,
                                              int tileSize) {
  const std::vector<Layout> layouts = levelLayouts(base);
  const int n = int(layouts.size());
  std::vector<Imf::Header> headers;
  for (int k = 0; k < n; ++k)
    headers.push_back(levelHeader(base, layouts[std::size_t(k)], meta, k, n, tileSize));
  return headers;
}

void detail::writeCoarserLevels(Imf::MultiPartOutputFile& file, EnvMap level, int first,
                                const ProgressFn& progress, double done, double total) {
  const bool half = level.meta.pixelType == PixelType::Half;
  if (half) roundToHalf(level.rgb.data(), level.rgb.size());
  std::vector<Imath::half> halves;
  for (int k = first; k < file.parts(); ++k) {
    // The next level is made (on the cores OpenEXR's compression leaves) while this one's tiles
    // are written.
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

namespace {

// Writes base (guard kRenderGuard, texels as stored) and the levels made from it, each level
// computed from the previous one as stored.
void writeLevels(const EnvMap& base, const std::string& path, int tileSize,
                 const ProgressFn& progress) {
  initExrThreads();
  const std::vector<Imf::Header> headers = levelHeaders(base.layout, base.meta, tileSize);
  const int n = int(headers.size());
  double total = 0;
  for (const Layout& l : levelLayouts(base.layout)) total += double(l.texelCount());
  writeFileAtomically(path, [&](const std::string& tmp) {
    try {
      Imf::MultiPartOutputFile file(tmp.c_str(), headers.data(), n, false,
                                    Imf::globalThreadCount());
      const bool half = base.meta.pixelType == PixelType::Half;
      std::vector<Imath::half> halves;
      {
        Imf::TiledOutputPart part(file, 0);
        const int w = base.width(), h = base.height();
        for (int y0 = 0; y0 < h; y0 += tileSize) {
          const int rows = std::min(tileSize, h - y0);
          writeTileRows(part, base.rgb.data() + std::size_t(y0) * w * 3, y0, rows, w, half, halves);
          if (progress) progress(std::min(1.0, double(y0 + rows) * w / total));
        }
      }
      if (n > 1)
        writeCoarserLevels(file, nextLevel(base), 1, progress, double(base.layout.texelCount()),
                           total);
    } catch (const std::exception& e) {
      throw MapError(path + ": cannot write: " + what(e));
    }
    checkWritten(path, tmp, n, tileSize);
  });
}

void checkWritable(const EnvMap& map, const std::string& path, int tileSize) {
  const int w = map.width(), h = map.height();
  if (w <= 0 || h <= 0) throw MapError(path + ": cannot write a zero-size map");
  if (map.rgb.size() != std::size_t(w) * h * 3)
    throw MapError(path + ": map image holds " + std::to_string(map.rgb.size()) +
                   " floats, its layout needs " + std::to_string(std::size_t(w) * h * 3));
  if (!validTileSize(tileSize))
    throw MapError(path + ": tile size " + std::to_string(tileSize) +
                   " is not a power of two from 16 to 4096");
}

}  // namespace

void writeMap(const EnvMap& map, const std::string& path, const ProgressFn& progress,
              int tileSize) {
  checkWritable(map, path, tileSize);
  if (map.layout.guard() != kRenderGuard)
    return writeMap(withGuard(map, kRenderGuard), path, progress, tileSize);
  if (map.meta.pixelType == PixelType::Half) {
    EnvMap copy;
    copy.layout = map.layout;
    copy.meta = map.meta;
    copy.rgb = map.rgb;
    return writeMap(std::move(copy), path, progress, tileSize);
  }
  writeLevels(map, path, tileSize, progress);
}

void writeMap(EnvMap&& map, const std::string& path, const ProgressFn& progress, int tileSize) {
  checkWritable(map, path, tileSize);
  if (map.layout.guard() != kRenderGuard) map = withGuard(map, kRenderGuard);
  if (map.meta.pixelType == PixelType::Half) roundToHalf(map.rgb.data(), map.rgb.size());
  writeLevels(map, path, tileSize, progress);
}

std::shared_ptr<const TileSource> openTileSource(const std::string& path,
                                                 std::int64_t maxWholeBytes,
                                                 const ProgressFn& progress) {
  const MapHeader h = readMapHeader(path);
  if (h.tiled) {
    try {
      return std::make_shared<TiledFileSource>(path, h);
    } catch (const MapError&) {
      throw;
    } catch (const std::exception& e) {
      throw MapError(path + ": cannot open the tiled map: " + what(e));
    }
  }
  return std::make_shared<NamedSource>(path,
                                       memoryTileSource(readMap(path, maxWholeBytes, progress)));
}

EnvMap readLevel(const TileSource& source, int level, const ProgressFn& progress) {
  if (level < 0 || level >= int(source.levels().size()))
    throw MapError(source.name() + ": no level " + std::to_string(level) + " in a map of " +
                   std::to_string(source.levels().size()));
  const TileLevel& l = source.levels()[std::size_t(level)];
  EnvMap m = allocateEnvMap(l.layout, Fill::None);
  m.meta = source.metadata();
  const int T = source.tileSize(), w = m.width(), h = m.height();
  // Bands of at least 64 tiles, so that every core has tiles to decode between two reports.
  const int band = std::max(1, 64 / l.tilesX);
  for (int ty0 = 0; ty0 < l.tilesY; ty0 += band) {
    const int ty1 = std::min(l.tilesY, ty0 + band);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, (ty1 - ty0) * l.tilesX), [&](const tbb::blocked_range<int>& r) {
          std::vector<float> tile(std::size_t(T) * T * 4);
          for (int t = r.begin(); t != r.end(); ++t) {
            const int tx = t % l.tilesX, ty = ty0 + t / l.tilesX;
            source.readTile(level, tx, ty, tile.data());
            const int x0 = tx * T, y0 = ty * T, x1 = std::min(w, x0 + T), y1 = std::min(h, y0 + T);
            for (int y = y0; y < y1; ++y) {
              const float* in = tile.data() + std::size_t(y - y0) * T * 4;
              float* o = m.texel(x0, y);
              for (int x = x0; x < x1; ++x, in += 4, o += 3)
                o[0] = in[0], o[1] = in[1], o[2] = in[2];
            }
          }
        });
    if (progress) progress(double(ty1) / double(l.tilesY));
  }
  return m;
}

}  // namespace occ
