#include "engine/maps/tiled_map_writer.hpp"

#include "engine/io/atomic_write.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/maps/tiled_map_detail.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <cstring>
#include <future>
#include <memory>
#include <optional>
#include <stdexcept>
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

std::int64_t mapBandBytes(const Layout& layout, int bandRows, int tileSize) {
  const std::vector<Layout> levels = levelLayouts(layout);
  const std::int64_t row = std::int64_t(layout.width()) * 12;
  const std::int64_t level1 = levels.size() > 1 ? levels[1].texelCount() * 12 : 0;
  return row * (2 * mapBandRows(layout, bandRows, tileSize) + tileSize) + level1;
}

namespace {

// Bytes in blocks (growing never copies, so never holds twice what it has).
class ScratchBytes {
 public:
  static constexpr std::size_t kBlock = std::size_t(4) << 20;
  std::uint64_t size() const { return size_; }
  void write(std::uint64_t pos, const char* c, std::size_t n) {
    if (pos > size_) {  // a gap (OpenEXR leaves none) reads as zeros
      const std::vector<char> zeros(std::size_t(pos - size_), '\0');
      write(size_, zeros.data(), zeros.size());
    }
    for (; n > 0;) {
      const std::size_t b = std::size_t(pos / kBlock), o = std::size_t(pos % kBlock);
      // Not zeroed: every byte up to size() is written before it is read.
      while (blocks_.size() <= b) blocks_.push_back(std::unique_ptr<char[]>(new char[kBlock]));
      const std::size_t k = std::min(n, kBlock - o);
      std::memcpy(blocks_[b].get() + o, c, k);
      pos += k, c += k, n -= k;
    }
    size_ = std::max<std::uint64_t>(size_, pos);
  }
  void read(std::uint64_t pos, char* c, std::size_t n) const {
    if (pos + n > size_) throw std::runtime_error("level 1 scratch: read past its end");
    for (; n > 0;) {
      const std::size_t b = std::size_t(pos / kBlock), o = std::size_t(pos % kBlock);
      const std::size_t k = std::min(n, kBlock - o);
      std::memcpy(c, blocks_[b].get() + o, k);
      pos += k, c += k, n -= k;
    }
  }

 private:
  std::vector<std::unique_ptr<char[]>> blocks_;
  std::uint64_t size_ = 0;
};

class ScratchOut final : public Imf::OStream {
 public:
  explicit ScratchOut(ScratchBytes& b) : Imf::OStream("level 1 scratch"), b_(b) {}
  void write(const char c[], int n) override {
    b_.write(pos_, c, std::size_t(n));
    pos_ += std::uint64_t(n);
  }
  std::uint64_t tellp() override { return pos_; }
  void seekp(std::uint64_t pos) override { pos_ = pos; }

 private:
  ScratchBytes& b_;
  std::uint64_t pos_ = 0;
};

class ScratchIn final : public Imf::IStream {
 public:
  explicit ScratchIn(const ScratchBytes& b) : Imf::IStream("level 1 scratch"), b_(b) {}
  bool read(char c[], int n) override {
    b_.read(pos_, c, std::size_t(n));
    pos_ += std::uint64_t(n);
    return pos_ < b_.size();
  }
  std::uint64_t tellg() override { return pos_; }
  void seekg(std::uint64_t pos) override { pos_ = pos; }

 private:
  const ScratchBytes& b_;
  std::uint64_t pos_ = 0;
};

// Level 1 while level 0 is written, as its rows are made: a scanline OpenEXR file in memory,
// RLE (lossless, so read back it is the level as made). On a 16K panorama's level 1 (257 MiB as
// half) it saved 80 MiB of the peak for 0.2 s of CPU; ZIP at zlib's fastest level saved 120 MiB
// for about 1 s (of the 10 s an 8K conversion takes), so RLE. The exact texels are filled in
// afterwards (finishInto).
class Level1Scratch {
 public:
  Level1Scratch(const Layout& level, bool half) : layout_(level), half_(half), out_(bytes_) {
    Imf::Header h(level.width(), level.height());
    h.compression() = Imf::RLE_COMPRESSION;
    for (const char* c : {"R", "G", "B"}) h.channels().insert(c, Imf::Channel(type()));
    file_.emplace(out_, h, Imf::globalThreadCount());
  }
  // Rows y0 .. y0 + rows - 1 (Imath::half or float, as stored), the next ones of the level.
  void add(int y0, int rows, const void* texels) {
    const std::size_t xs = 3 * (half_ ? sizeof(Imath::half) : sizeof(float));
    file_->setFrameBuffer(frameBuffer(static_cast<const char*>(texels), y0, rows, xs));
    file_->writePixels(rows);
  }
  // The level as float (the scratch released).
  EnvMap read() {
    file_.reset();
    EnvMap level = allocateEnvMap(layout_, Fill::None);  // every texel read below
    {
      ScratchIn in(bytes_);
      Imf::InputFile f(in, Imf::globalThreadCount());
      Imf::FrameBuffer fb;
      const char* names[3] = {"R", "G", "B"};
      char* p = reinterpret_cast<char*>(level.rgb.data());
      for (int c = 0; c < 3; ++c)
        fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, p + c * sizeof(float), Imath::V2i(0, 0),
                                             level.width(), level.height(), 3 * sizeof(float),
                                             3 * sizeof(float) * std::size_t(level.width())));
      f.setFrameBuffer(fb);
      f.readPixels(0, level.height() - 1);
    }
    bytes_ = {};
    return level;
  }

 private:
  Imf::PixelType type() const { return half_ ? Imf::HALF : Imf::FLOAT; }
  Imf::FrameBuffer frameBuffer(const char* p, int y0, int rows, std::size_t xs) const {
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c],
                Imf::Slice::Make(type(), p + c * (xs / 3), Imath::V2i(0, y0), layout_.width(), rows,
                                 xs, xs * std::size_t(layout_.width())));
    return fb;
  }

  Layout layout_;
  bool half_;
  ScratchBytes bytes_;
  ScratchOut out_;
  std::optional<Imf::OutputFile> file_;
};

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
    // Level 1's rows go to a compressed scratch as they are made, not held.
    std::optional<Level1Scratch> scratch;
    std::optional<NextLevelStream> next;
    if (n > 1) {
      scratch.emplace(levelLayouts(layout)[1], half);
      next.emplace(layout, half,
                   [&](int y0, int rows, const void* texels) { scratch->add(y0, rows, texels); });
    }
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
        try {
          if (next) next->addRows(y0, rows, rgb);
          // Level 1 is finished while the last band's tiles are compressed.
          if (next && b + 1 == bands)
            level1 = std::async(std::launch::async, [&] {
              EnvMap l = scratch->read();
              next->finishInto(l);
              l.meta = meta;
              return l;
            });
          writeTileRows(part, rgb, y0, rows, w, half, halves);
        } catch (const std::exception& e) {
          throw MapError(path + ": cannot write: " + what(e));
        }
        if (progress) progress(std::min(1.0, double(y0 + rows) * w / total));
      }
    }
    for (TexelBuffer& b : buffers) b = {};
    if (level1.valid()) {
      try {
        EnvMap l1 = level1.get();
        next.reset();
        scratch.reset();
        writeCoarserLevels(*file, std::move(l1), 1, progress, double(layout.texelCount()), total);
      } catch (const std::exception& e) {
        throw MapError(path + ": cannot write: " + what(e));
      }
    }
    file.reset();
    checkWritten(path, tmp, n, tileSize);
  });
}

}  // namespace occ
