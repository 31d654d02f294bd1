#include "engine/maps/tiled_map_writer.hpp"

#include "engine/io/atomic_write.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/maps/tiled_map_detail.hpp"

#include <OpenEXR/ImfThreading.h>
#include <fcntl.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace occ {

using namespace detail;

int mapBandRows(const Layout& layout, int bandRows, int tileSize) {
  const int tiles = std::max(1, (std::max(bandRows, 1) + tileSize - 1) / tileSize);
  return int(std::min<std::int64_t>(std::int64_t(tiles) * tileSize, layout.height()));
}

int bandRowsFor(const Layout& layout, std::int64_t budget) {
  const std::int64_t bytes = std::min<std::int64_t>(budget / 16, std::int64_t(12) << 20);
  return int(
      std::clamp<std::int64_t>(bytes / (std::int64_t(layout.width()) * 12), 1, layout.height()));
}

namespace {

constexpr std::int64_t kFloatTexel = 3 * sizeof(float);

// The bands of level `level` (k >= 1) as it is read back: the rows that hold about what a band
// of level 0 holds, whole rows of tiles.
int levelBandRows(const Layout& level, std::int64_t bandBytes, int tileSize) {
  return mapBandRows(level, int(bandBytes / (std::int64_t(level.width()) * kFloatTexel)), tileSize);
}

// A coarser level no larger than a band of level 0 is held whole (as float), and it and the
// levels after it are made and written as writeMap makes them; a larger one waits in a scratch
// file.
bool heldWhole(const Layout& level, std::int64_t bandBytes) {
  return level.texelCount() * kFloatTexel <= bandBytes;
}

// What writeTileRows and OpenEXR's compression hold for a part of width w: a row of tiles as
// half, and a tile's uncompressed and compressed buffers for two tiles per thread (of the
// thread count initExrThreads gives OpenEXR, whether or not it has yet).
std::int64_t tileRowBytes(int w, int tileSize) {
  const std::int64_t tile = std::int64_t(tileSize) * tileSize * kFloatTexel;
  const std::int64_t threads = std::max(1u, std::thread::hardware_concurrency());
  return std::int64_t(tileSize) * w * 6 + 2 * (threads + 1) * 2 * tile;
}

}  // namespace

std::int64_t mapBandBytes(const Layout& layout, int bandRows, int tileSize) {
  const std::vector<Layout> levels = levelLayouts(layout);
  const int n = int(levels.size());
  const int band = mapBandRows(layout, bandRows, tileSize);
  const std::int64_t bandBytes = std::int64_t(band) * layout.width() * kFloatTexel;
  // Level k's stream into level k + 1 and, when that is held whole, level k + 1.
  auto next = [&](int k, int rows) -> std::int64_t {
    if (k + 1 >= n) return 0;
    const Layout& c = levels[std::size_t(k + 1)];
    return NextLevelStream::bytesHeld(levels[std::size_t(k)], false, rows) +
           (heldWhole(c, bandBytes) ? c.texelCount() * kFloatTexel : 0);
  };
  // Level 0: two bands, as float and (half maps) as half.
  std::int64_t most =
      2 * bandBytes * 3 / 2 + tileRowBytes(layout.width(), tileSize) + next(0, band);
  for (int k = 1; k < n; ++k) {
    const Layout& l = levels[std::size_t(k)];
    if (heldWhole(l, bandBytes)) {
      // writeCoarserLevels: this level and the next one made while it is written.
      most =
          std::max(most, l.texelCount() * kFloatTexel * 5 / 4 + tileRowBytes(l.width(), tileSize));
      break;
    }
    // A band read back (and its halves as read), the exact texels of the stream that made it.
    const int rows = levelBandRows(l, bandBytes, tileSize);
    const std::int64_t read = std::int64_t(rows) * l.width() * (kFloatTexel + 6);
    most = std::max(most, read + tileRowBytes(l.width(), tileSize) + next(k, rows) +
                              NextLevelStream::bytesHeld(levels[std::size_t(k - 1)], false, 0));
  }
  return most;
}

namespace {

// The rows of a coarser level as its stream makes them (Imath::half or float, as the map
// stores them, the exact texels not yet filled in), read back band by band once the finer
// level is done: in a scratch file beside the map's temporary file, or whole in memory for a
// level no larger than a band. The file has no name (O_TMPFILE), or is unlinked as soon as it
// is made where the file system has no such files (nothing is left behind, whatever ends the
// process), and lives in the page cache: the rows of a 32768-wide map's level 1 (1.9 GiB as
// float) are not the process's memory.
class LevelRows {
 public:
  LevelRows(const Layout& level, bool half, bool whole, const std::string& besides)
      : layout_(level), half_(half) {
    if (whole) {
      whole_ = allocateEnvMap(level, Fill::None);  // every row is added before it is read
      return;
    }
    const std::filesystem::path parent = std::filesystem::path(besides).parent_path();
    const std::string dir = parent.empty() ? std::string(".") : parent.string();
    // A file with no name at all where the file system can (O_TMPFILE): no signal can leave it
    // behind. Elsewhere a named one, unlinked at once.
    fd_ = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
    if (fd_ < 0) {
      std::string name = dir;
      name += "/.occ-level-XXXXXX";
      fd_ = ::mkstemp(name.data());
      if (fd_ < 0)
        throw std::runtime_error("cannot make a scratch file beside it: " +
                                 std::string(std::strerror(errno)));
      ::unlink(name.c_str());
    }
  }
  ~LevelRows() {
    if (fd_ >= 0) ::close(fd_);
  }
  LevelRows(const LevelRows&) = delete;
  LevelRows& operator=(const LevelRows&) = delete;

  bool whole() const { return fd_ < 0; }

  // Rows y0 .. y0 + rows - 1, the next ones of the level (as NextLevelStream hands them over).
  void add(int y0, int rows, const void* texels) {
    const std::size_t n = std::size_t(rows) * std::size_t(layout_.width()) * 3;
    if (whole()) {
      float* o = whole_.texel(0, y0);
      if (!half_) {
        std::memcpy(o, texels, n * sizeof(float));
        return;
      }
      const auto* h = static_cast<const Imath::half*>(texels);
      for (std::size_t k = 0; k < n; ++k) o[k] = float(h[k]);
      return;
    }
    const char* p = static_cast<const char*>(texels);
    std::size_t left = n * valueBytes();
    auto at = off_t(std::int64_t(y0) * rowBytes());
    while (left > 0) {
      const ssize_t k = ::pwrite(fd_, p, left, at);
      if (k <= 0)
        throw std::runtime_error("cannot write its scratch file: " +
                                 std::string(k < 0 ? std::strerror(errno) : "nothing written"));
      p += k, left -= std::size_t(k), at += k;
    }
  }

  // The level whole (only when whole()).
  EnvMap& level() { return whole_; }

  // Rows y0 .. y0 + rows - 1 as float into rgb; halves: scratch.
  void read(int y0, int rows, float* rgb, std::vector<Imath::half>& halves) const {
    const std::size_t n = std::size_t(rows) * std::size_t(layout_.width()) * 3;
    if (half_) halves.resize(n);
    char* p = half_ ? reinterpret_cast<char*>(halves.data()) : reinterpret_cast<char*>(rgb);
    std::size_t left = n * valueBytes();
    auto at = off_t(std::int64_t(y0) * rowBytes());
    while (left > 0) {
      const ssize_t k = ::pread(fd_, p, left, at);
      if (k <= 0)
        throw std::runtime_error("cannot read its scratch file back: " +
                                 std::string(k < 0 ? std::strerror(errno) : "it ended early"));
      p += k, left -= std::size_t(k), at += k;
    }
    if (!half_) return;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, std::size_t(1) << 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k)
                          rgb[k] = float(halves[k]);
                      });
  }

 private:
  std::size_t valueBytes() const { return half_ ? sizeof(Imath::half) : sizeof(float); }
  std::int64_t rowBytes() const {
    return std::int64_t(layout_.width()) * 3 * std::int64_t(valueBytes());
  }

  Layout layout_;
  bool half_;
  EnvMap whole_;
  int fd_ = -1;
};

// A level on its way: its rows as its stream (from the finer level) makes them.
struct Pending {
  std::unique_ptr<LevelRows> rows;
  std::unique_ptr<NextLevelStream> stream;
};

// The stream of `finer` into the next level, its rows kept in LevelRows.
Pending pendingAfter(const Layout& finer, const Layout& coarser, bool half, std::int64_t bandBytes,
                     const std::string& besides) {
  Pending p;
  p.rows = std::make_unique<LevelRows>(coarser, half, heldWhole(coarser, bandBytes), besides);
  LevelRows* rows = p.rows.get();
  p.stream = std::make_unique<NextLevelStream>(
      finer, half, [rows](int y0, int n, const void* texels) { rows->add(y0, n, texels); });
  return p;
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
  const std::vector<Layout> levels = levelLayouts(layout);
  const int n = int(headers.size());
  double total = 0;
  for (const Layout& l : levels) total += double(l.texelCount());
  const int w = layout.width(), h = layout.height(), band = mapBandRows(layout, bandRows, tileSize);
  const std::int64_t bandBytes = std::int64_t(band) * w * kFloatTexel;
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
    // Level 1's rows go to its scratch as they are made.
    Pending next;
    if (n > 1) {
      try {
        next = pendingAfter(layout, levels[1], half, bandBytes, tmp);
      } catch (const std::exception& e) {
        throw MapError(path + ": cannot write: " + what(e));
      }
    }
    std::vector<Imath::half> halves;
    {
      // Two bands: the next one is filled (and rounded) on another thread while this one's
      // level 1 rows are made and its tiles compressed. Every value is filled before it is read.
      // A half map's bands are also kept as half, as rounded, for its tiles.
      TexelBuffer buffers[2];
      std::vector<Imath::half, DefaultInitAllocator<Imath::half>> bandHalves[2];
      for (int b = 0; b < 2; ++b) {
        resizeZeroed(buffers[b], std::size_t(band) * w * 3, Fill::None);
        if (half) bandHalves[b].resize(std::size_t(band) * w * 3);
      }
      auto produce = [&](int b) {
        const int y0 = b * band, rows = std::min(band, h - y0);
        float* rgb = buffers[b % 2].data();
        fill(y0, rows, rgb);
        if (half) roundToHalf(rgb, bandHalves[b % 2].data(), std::size_t(rows) * w * 3);
      };
      Imf::TiledOutputPart part(*file, 0);
      std::future<void> ahead = std::async(std::launch::async, produce, 0);
      for (int b = 0; b < bands; ++b) {
        ahead.get();  // band b, or the exception filling it
        if (b + 1 < bands) ahead = std::async(std::launch::async, produce, b + 1);
        const int y0 = b * band, rows = std::min(band, h - y0);
        const float* rgb = buffers[b % 2].data();
        try {
          // Level 1's rows are made while this band's tiles are compressed.
          std::future<void> coarser;
          if (next.stream)
            coarser = std::async(std::launch::async, [&] { next.stream->addRows(y0, rows, rgb); });
          if (half)
            writeTileRows(part, bandHalves[b % 2].data(), y0, rows, w);
          else
            writeTileRows(part, rgb, y0, rows, w, false, halves);
          if (coarser.valid()) coarser.get();
        } catch (const std::exception& e) {
          throw MapError(path + ": cannot write: " + what(e));
        }
        if (progress) progress(std::min(1.0, double(y0 + rows) * w / total));
      }
    }
    // Each coarser level read back band by band from its scratch, its exact texels filled in,
    // written and streamed into the next one's scratch, until one is held whole.
    double done = double(layout.texelCount());
    try {
      for (int k = 1; k < n; ++k) {
        const Layout& l = levels[std::size_t(k)];
        if (next.rows->whole()) {
          EnvMap& whole = next.rows->level();
          next.stream->finishInto(whole);
          whole.meta = meta;
          next.stream.reset();
          writeCoarserLevels(*file, std::move(whole), k, progress, done, total);
          break;
        }
        next.stream->finishExact();
        Pending after;
        if (k + 1 < n) after = pendingAfter(l, levels[std::size_t(k + 1)], half, bandBytes, tmp);
        const int lw = l.width(), lh = l.height(), rows = levelBandRows(l, bandBytes, tileSize);
        TexelBuffer rgb;
        resizeZeroed(rgb, std::size_t(rows) * lw * 3, Fill::None);  // each band is read whole
        std::vector<Imath::half> read;
        Imf::TiledOutputPart part(*file, k);
        for (int y0 = 0; y0 < lh; y0 += rows) {
          const int m = std::min(rows, lh - y0);
          next.rows->read(y0, m, rgb.data(), read);
          next.stream->finishRows(y0, m, rgb.data());
          std::future<void> coarser;
          if (after.stream)
            coarser =
                std::async(std::launch::async, [&] { after.stream->addRows(y0, m, rgb.data()); });
          writeTileRows(part, rgb.data(), y0, m, lw, half, halves);
          if (coarser.valid()) coarser.get();
          done += double(m) * lw;
          if (progress) progress(std::min(1.0, done / total));
        }
        next = std::move(after);
      }
    } catch (const std::exception& e) {
      throw MapError(path + ": cannot write: " + what(e));
    }
    file.reset();
    checkWritten(path, tmp, n, tileSize);
  });
}

}  // namespace occ
