#include "engine/maps/map_file.hpp"

#include "engine/io/atomic_write.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTileDescriptionAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <OpenEXR/ImfVersion.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include <csignal>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

namespace occ {

namespace fs = std::filesystem;

namespace {

using namespace detail;

constexpr int kMaxSide = 1'000'000;  // the geometry module's limit on texels a side
constexpr int kMaxParts = 1000;      // parts of a multi-part file (a tiled map has at most 18)

std::int64_t fileSize(const std::string& path) {
  std::error_code ec;
  const auto n = fs::file_size(path, ec);
  return ec ? -1 : std::int64_t(n);
}

// The size of a fixed-size attribute type of OpenEXR's, -1 for the others.
int fixedAttributeSize(const std::string& type) {
  static const std::pair<const char*, int> sizes[] = {
      {"int", 4},        {"float", 4},       {"double", 8},     {"compression", 1},
      {"lineOrder", 1},  {"envmap", 1},      {"deepImageState", 1}, {"box2i", 16},
      {"box2f", 16},     {"v2i", 8},         {"v2f", 8},        {"v2d", 16},
      {"v3i", 12},       {"v3f", 12},        {"v3d", 24},       {"m33f", 36},
      {"m33d", 72},      {"m44f", 64},       {"m44d", 128},     {"rational", 8},
      {"timecode", 8},   {"keycode", 28},    {"chromaticities", 32}, {"tiledesc", 9}};
  for (const auto& [name, bytes] : sizes)
    if (type == name) return bytes;
  return -1;
}

// True when a chlist, preview or stringvector value is exactly `v` long by its own contents.
bool valueFillsItsSize(const std::string& type, const std::string& v) {
  const std::size_t n = v.size();
  if (type == "chlist") {  // (name\0, 16 bytes)* then \0
    std::size_t p = 0;
    while (p < n && v[p] != '\0') {
      const std::size_t end = v.find('\0', p);
      if (end == std::string::npos || end - p > 255) return false;
      p = end + 1 + 16;
    }
    return p + 1 == n;
  }
  if (type == "preview") {  // width, height, then width * height RGBA bytes
    if (n < 8) return false;
    const std::uint64_t w = littleEndian32(v.data()), h = littleEndian32(v.data() + 4);
    return 8 + w * h * 4 == n;
  }
  // stringvector: (int32 length, bytes)*
  std::size_t p = 0;
  while (p < n) {
    if (n - p < 4) return false;
    const std::int32_t len = std::int32_t(littleEndian32(v.data() + p));
    p += 4;
    if (len < 0 || std::size_t(len) > n - p) return false;
    p += std::size_t(len);
  }
  return true;
}

// Walks the headers' attribute lists (name\0 type\0 int32 size, data; every header of a
// multi-part file, whose list ends with an empty header) before OpenEXR parses them, so that a
// corrupt size can never make the parser allocate more than the file holds.
void checkHeaderBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path + ": cannot be opened for reading");
  const std::int64_t size = fileSize(path);
  char magic[8];
  if (size < 8 || !in.read(magic, 8)) throw MapError(path + ": not an OpenEXR file (too short)");
  if (!Imf::isImfMagic(magic)) throw MapError(path + ": not an OpenEXR file (bad magic number)");
  const bool multipart = Imf::isMultiPart(int(littleEndian32(magic + 4)));
  std::int64_t pos = 8;
  int count = 0;
  // Reads one attribute; false at the header's end (an empty name).
  const auto attribute = [&]() {
    if (++count > 10000) throw MapError(path + ": corrupt OpenEXR header (too many attributes)");
    std::string name, type;
    for (std::string* s : {&name, &type}) {
      char c;
      while (in.get(c) && c != '\0') {
        if (s->size() >= 255) throw MapError(path + ": corrupt OpenEXR header (attribute name too long)");
        s->push_back(c);
      }
      if (!in) throw MapError(path + ": truncated OpenEXR header");
      pos += std::int64_t(s->size()) + 1;
      if (s == &name && name.empty()) return false;  // end of the header
    }
    char b[4];
    if (!in.read(b, 4)) throw MapError(path + ": truncated OpenEXR header");
    pos += 4;
    const std::int32_t n = std::int32_t(littleEndian32(b));
    if (n < 0 || pos + n > size)
      throw MapError(path + ": corrupt OpenEXR header (attribute '" + name + "' of " +
                     std::to_string(n) + " bytes in a file of " + std::to_string(size) + ")");
    // OpenEXR reads several types by their contents, not by the size field: a value that
    // disagrees with its size would desynchronise its parser from this walk, and its next
    // "size" (any 32-bit number) would then be allocated (found by fuzz_map: a 1 KiB file
    // asking for 925 MB). So the value must fill exactly its size.
    const std::string bad = path + ": corrupt OpenEXR header (attribute '" + name + "' of type " +
                            type + " does not fill its " + std::to_string(n) + " bytes)";
    if (const int fixed = fixedAttributeSize(type); fixed >= 0) {
      if (n != fixed) throw MapError(bad);
      in.seekg(n, std::ios::cur);
    } else if (type == "chlist" || type == "preview" || type == "stringvector") {
      std::string v(std::size_t(n), '\0');
      if (!in.read(v.data(), n)) throw MapError(path + ": truncated OpenEXR header");
      if (!valueFillsItsSize(type, v)) throw MapError(bad);
    } else {
      in.seekg(n, std::ios::cur);  // read by its size (string, floatvector, unknown types)
    }
    pos += n;
    return true;
  };
  for (int part = 0;; ++part) {
    if (part >= kMaxParts) throw MapError(path + ": corrupt OpenEXR header (too many parts)");
    while (attribute()) {
    }
    if (!multipart) return;
    if (in.peek() == '\0') return;  // the empty header that ends a multi-part file's list
    if (!in) throw MapError(path + ": truncated OpenEXR header");
  }
}

template <class A>
const A* attr(const Imf::Header& h, const char* name) {
  return h.findTypedAttribute<A>(name);
}

MapHeader parseHeader(const std::string& path, const Imf::Header& h) {
  MapHeader out;
  const Imath::Box2i dw = h.dataWindow();
  const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1;
  const std::int64_t hgt = std::int64_t(dw.max.y) - dw.min.y + 1;
  if (w <= 0 || hgt <= 0) throw MapError(path + ": zero-size image");
  if (w > kMaxSide || hgt > kMaxSide)
    throw MapError(path + ": image of " + std::to_string(w) + " x " + std::to_string(hgt) +
                   " texels is larger than any map (at most 1000000 a side)");
  out.width = int(w);
  out.height = int(hgt);
  out.bytesInMemory = w * hgt * 3 * std::int64_t(sizeof(float));

  const Imf::ChannelList& ch = h.channels();
  const Imf::Channel* r = ch.findChannel("R");
  const Imf::Channel* y = ch.findChannel("Y");
  const Imf::Channel* any = r ? r : y;
  if (!any) throw MapError(path + ": no R, G, B (or Y) channels");
  if (ch.findChannel("R") && (!ch.findChannel("G") || !ch.findChannel("B")))
    throw MapError(path + ": has an R channel but no G or B channel");
  out.meta.pixelType = any->type == Imf::HALF ? PixelType::Half : PixelType::Float;

  if (const auto* a = attr<Imf::IntAttribute>(h, kAttrVersion)) out.meta.formatVersion = a->value();
  if (const auto* a = attr<Imf::StringAttribute>(h, kAttrSource)) out.meta.source = a->value();
  if (const auto* a = attr<Imf::StringAttribute>(h, kAttrCreatedBy)) out.meta.createdBy = a->value();
  // The photograph's attributes are optional: a value that is not finite is taken as absent.
  auto finite = [&](const char* name) -> std::optional<double> {
    const auto* a = attr<Imf::DoubleAttribute>(h, name);
    return a && std::isfinite(a->value()) ? std::optional<double>(a->value()) : std::nullopt;
  };
  out.meta.headingDeg = finite(kAttrHeading);
  out.meta.horizonPitchDeg = finite(kAttrHorizonPitch).value_or(0.0);
  out.meta.horizonRollDeg = finite(kAttrHorizonRoll).value_or(0.0);
  const auto* cy = attr<Imf::V2dAttribute>(h, kAttrCoveredYaw);
  const auto* cp = attr<Imf::V2dAttribute>(h, kAttrCoveredPitch);
  if (cy && cp && std::isfinite(cy->value().x + cy->value().y + cp->value().x + cp->value().y))
    out.meta.covered =
        MapMetadata::Covered{cy->value().x, cy->value().y, cp->value().x, cp->value().y};

  const auto* layoutAttr = attr<Imf::StringAttribute>(h, kAttrLayout);
  if (!layoutAttr) {
    // A plain EXR: an equirectangular panorama when 2:1 (docs/map-format.md).
    if (w != 2 * hgt)
      throw MapError(path + ": not an OCC map (no " + kAttrLayout + " attribute) and not a 2:1 "
                     "equirectangular image (" + std::to_string(w) + " x " + std::to_string(hgt) + ")");
    out.layout = Layout::fromWidth(LayoutKind::LatLong, int(w), 0);
    out.isOccMap = false;
    out.meta.formatVersion = kMapFormatVersion;
    return out;
  }
  out.isOccMap = true;
  if (out.meta.formatVersion > kMapFormatVersion)
    throw MapError(path + ": OCC map format version " + std::to_string(out.meta.formatVersion) +
                   " is newer than this program's (" + std::to_string(kMapFormatVersion) + ")");
  const auto kind = parseLayoutKind(layoutAttr->value());
  if (!kind) throw MapError(path + ": unknown layout '" + layoutAttr->value() + "'");
  const auto* deltaAttr = attr<Imf::DoubleAttribute>(h, kAttrDelta);
  const auto* guardAttr = attr<Imf::IntAttribute>(h, kAttrGuard);
  if (!deltaAttr) throw MapError(path + ": OCC map without an " + kAttrDelta + " attribute");
  if (!guardAttr) throw MapError(path + ": OCC map without an " + kAttrGuard + " attribute");
  const double delta = deltaAttr->value();
  const int guard = guardAttr->value();
  if (!(delta >= 1e-6 && delta <= 1.0))
    throw MapError(path + ": " + kAttrDelta + " = " + std::to_string(delta) + " is not in [1e-6, 1]");
  if (guard < 0 || guard > 64)
    throw MapError(path + ": " + kAttrGuard + " = " + std::to_string(guard) + " is not in [0, 64]");
  try {
    out.layout = Layout::fromDelta(*kind, delta, guard);
  } catch (const std::exception& e) {
    throw MapError(path + ": " + e.what());
  }
  if (out.layout.width() != w || out.layout.height() != hgt)
    throw MapError(path + ": image is " + std::to_string(w) + " x " + std::to_string(hgt) +
                   " but layout " + std::string(layoutName(*kind)) + " with delta " +
                   std::to_string(delta) + " and guard " + std::to_string(guard) + " needs " +
                   std::to_string(out.layout.width()) + " x " + std::to_string(out.layout.height()));
  return out;
}

// The level table of a tiled map (MapHeader::tiled): part k is level k, the layout
// levelLayouts gives, in square ONE_LEVEL tiles of one size, all parts of one pixel type, with
// occ:level = k; part 0 says how many levels (occ:levels). `out` is part 0's parse.
void parseLevelTable(const std::string& path, const std::vector<Imf::Header>& parts,
                     MapHeader& out) {
  const Imf::Header& h0 = parts[0];
  const auto* levelsAttr = attr<Imf::IntAttribute>(h0, kAttrLevels);
  if (!levelsAttr || !out.isOccMap) return;  // another program's multi-part file: read part 0 whole
  const auto bad = [&](int k, const std::string& why) {
    return MapError(path + ": corrupt tiled OCC map (level " + std::to_string(k) + " " + why + ")");
  };
  const std::vector<Layout> layouts = levelLayouts(out.layout);
  if (levelsAttr->value() != int(parts.size()) || parts.size() != layouts.size())
    throw MapError(path + ": corrupt tiled OCC map (" + std::string(kAttrLevels) + " = " +
                   std::to_string(levelsAttr->value()) + ", " + std::to_string(parts.size()) +
                   " parts, the layout has " + std::to_string(layouts.size()) + " levels)");
  if (out.layout.guard() != kRenderGuard)
    throw bad(0, "has guard " + std::to_string(out.layout.guard()) + ", not " +
                     std::to_string(kRenderGuard));
  std::int64_t tiles = 0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Imf::Header& h = parts[k];
    const int level = int(k);
    if (!h.hasType() || h.type() != Imf::TILEDIMAGE || !h.hasTileDescription())
      throw bad(level, "is not tiled");
    const Imf::TileDescription td = h.tileDescription();
    if (td.mode != Imf::ONE_LEVEL || td.xSize != td.ySize || !validTileSize(int(td.xSize)))
      throw bad(level,
                "has " + std::to_string(td.xSize) + " x " + std::to_string(td.ySize) +
                    " tiles of level mode " + std::to_string(int(td.mode)) +
                    "; a tiled map has square ONE_LEVEL tiles of 16 to 4096, a power of two");
    if (k == 0) out.tileSize = int(td.xSize);
    if (int(td.xSize) != out.tileSize) throw bad(level, "has another tile size than level 0");
    const auto* levelAttr = attr<Imf::IntAttribute>(h, kAttrLevel);
    if (!levelAttr || levelAttr->value() != level)
      throw bad(level, "has no " + std::string(kAttrLevel) + " = " + std::to_string(level));
    const MapHeader hk = k == 0 ? out : parseHeader(path, h);
    if (!(hk.layout == layouts[k]))
      throw bad(level, "is " + std::to_string(hk.width) + " x " + std::to_string(hk.height) +
                           ", not the " + std::to_string(layouts[k].width()) + " x " +
                           std::to_string(layouts[k].height()) + " of its layout");
    if (hk.meta.pixelType != out.meta.pixelType)
      throw bad(level, "has another pixel type than level 0");
    const TileLevel grid = tileLevel(layouts[k], out.tileSize);
    tiles += std::int64_t(grid.tilesX) * grid.tilesY;
  }
  // Every tile has an 8-byte offset in the file: a header claiming more tiles than that is
  // refused before OpenEXR allocates its offset tables.
  if (tiles * 8 > fileSize(path))
    throw MapError(path + ": corrupt tiled OCC map (" + std::to_string(tiles) +
                   " tiles in a file of " + std::to_string(fileSize(path)) + " bytes)");
  out.tiled = true;
  out.levels = int(parts.size());
}

}  // namespace

namespace detail {

void initExrThreads() {
  static std::once_flag once;
  std::call_once(once, [] {
    Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
  });
}

std::string what(const std::exception& e) {
  std::string s = e.what();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace detail

MapHeader readMapHeader(const std::string& path) {
  checkHeaderBytes(path);
  try {
    Imf::StdIFStream is(path.c_str());
    char b[8];
    is.read(b, 8);
    int version = int(littleEndian32(b + 4));
    if (Imf::isNonImage(version)) throw MapError(path + ": a deep OpenEXR file, not an image");
    std::vector<Imf::Header> parts;
    do {
      Imf::Header h;
      h.readFrom(is, version);
      if (h.readsNothing()) break;
      parts.push_back(std::move(h));
    } while (Imf::isMultiPart(version));
    if (parts.empty()) throw MapError(path + ": corrupt OpenEXR header (no parts)");
    MapHeader out = parseHeader(path, parts[0]);
    // A map of one level is a single-part tiled file (OpenEXR writes one part so), whose header
    // need not name its type.
    if (Imf::isTiled(version) && !parts[0].hasType()) parts[0].setType(Imf::TILEDIMAGE);
    if (Imf::isMultiPart(version) || Imf::isTiled(version)) parseLevelTable(path, parts, out);
    return out;
  } catch (const MapError&) {
    throw;
  } catch (const std::exception& e) {
    throw MapError(path + ": corrupt OpenEXR header: " + what(e));
  }
}

bool isOccMapFile(const std::string& path) {
  try {
    return readMapHeader(path).isOccMap;
  } catch (const std::exception&) {
    return false;
  }
}

// Rows per readPixels call when progress is reported: several of the files' line blocks (16 for
// ZIP, 32 for PIZ), so that OpenEXR's threads still have blocks to share.
constexpr int kProgressRows = 256;

EnvMap readMap(const std::string& path, std::int64_t maxBytes, const ProgressFn& progress) {
  const MapHeader header = readMapHeader(path);
  if (header.bytesInMemory > maxBytes)
    throw MapError(path + ": " + std::to_string(header.width) + " x " + std::to_string(header.height) +
                   " texels need " + std::to_string(header.bytesInMemory >> 20) +
                   " MiB, more than the budget of " + std::to_string(maxBytes >> 20) + " MiB");
  if (header.tiled) {
    EnvMap map = readLevel(*openTileSource(path), 0, progress);
    map.meta = header.meta;
    return map;
  }
  initExrThreads();
  EnvMap map;
  map.layout = header.layout;
  map.meta = header.meta;
  try {
    Imf::InputFile file(path.c_str(), Imf::globalThreadCount());
    const Imf::Header& h = file.header();
    const Imath::Box2i dw = h.dataWindow();
    if (dw.max.x - dw.min.x + 1 != header.width || dw.max.y - dw.min.y + 1 != header.height)
      throw MapError(path + ": header changed while reading");
    // Not zeroed: readPixels writes every value of the data window (a channel the file lacks
    // gets its fill value), and a missing chunk throws; the pages are faulted in by OpenEXR's
    // threads as they decode (zeroing 1.5 GiB first cost a 16K panorama 0.4 s of CPU).
    resizeZeroed(map.rgb, std::size_t(header.width) * header.height * 3, Fill::None);
    // The frame buffer's origin is the data window's corner (which may be anywhere).
    char* base = reinterpret_cast<char*>(map.rgb.data()) -
                 (std::ptrdiff_t(dw.min.y) * header.width + dw.min.x) * std::ptrdiff_t(3 * sizeof(float));
    const std::size_t xs = 3 * sizeof(float), ys = xs * std::size_t(header.width);
    const bool rgb = h.channels().findChannel("R") != nullptr;
    Imf::FrameBuffer fb;
    // A frame buffer holds one slice a name: Y goes to red, copied to green and blue below.
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < (rgb ? 3 : 1); ++c)
      fb.insert(rgb ? names[c] : "Y", Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
    file.setFrameBuffer(fb);
    if (!file.isComplete()) throw MapError(path + ": truncated OpenEXR file (missing pixel data)");
    const double rows = double(dw.max.y - dw.min.y + 1);
    for (int y = dw.min.y; y <= dw.max.y; y += kProgressRows) {
      const int last = std::min(dw.max.y, y + kProgressRows - 1);
      file.readPixels(y, last);
      if (progress) progress(double(last + 1 - dw.min.y) / rows);
    }
    if (!rgb)
      for (std::size_t k = 0; k < map.rgb.size(); k += 3) map.rgb[k + 1] = map.rgb[k + 2] = map.rgb[k];
  } catch (const MapError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw MapError(path + ": out of memory while reading");
  } catch (const std::exception& e) {
    throw MapError(path + ": cannot read pixels (truncated or corrupt file): " + what(e));
  }
  return map;
}

}  // namespace occ
