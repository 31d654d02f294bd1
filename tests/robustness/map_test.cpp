// Hostile map files for the map reader (docs/robustness.md): truncated at every interesting
// length, corrupt header bytes, and headers claiming images far beyond the memory budget, which
// must be refused before anything is allocated. Every failure is a MapError whose message starts
// with the path.
#include "engine/maps/map_file.hpp"
#include "tests/robustness/robustness_util.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cstring>

using namespace occ;
using namespace occ::robustness;

namespace {

// A small valid OCC map (cross layout, 32 texels around, guard 2) with a gradient, as bytes.
std::string smallMapBytes(const fs::path& dir, PixelType type = PixelType::Half) {
  EnvMap m = EnvMap::allocate(Layout::fromWidth(LayoutKind::Cross, 32, 2));
  for (std::size_t i = 0; i < m.rgb.size(); ++i) m.rgb[i] = float(i % 97) / 16.0f;
  m.meta.pixelType = type;
  m.meta.source = "robustness test";
  const fs::path p = dir / "valid.exr";
  writeMap(m, p.string());
  return readBytes(p);
}

// A 16 x 8 plain 2:1 EXR (no occ: attributes; read as latlong) as oiiotool wrote it, as bytes.
std::string smallLatLongBytes() {
  const std::string b =
      readBytes(fs::path(OCC_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / "map" / "plain_latlong_16x8.exr");
  EXPECT_EQ(b.size(), 728u);
  return b;
}

// The offset just past the header's terminating empty attribute name (the header walk of
// OpenEXR's single-part scan-line files: name\0 type\0 int32 size, data; ... \0).
std::size_t headerEnd(const std::string& b) {
  std::size_t pos = 8;
  while (pos < b.size() && b[pos] != '\0') {
    pos = b.find('\0', pos) + 1;  // name
    pos = b.find('\0', pos) + 1;  // type
    std::int32_t size;
    std::memcpy(&size, b.data() + pos, 4);
    pos += 4 + std::size_t(size);
  }
  return pos + 1;
}

// The offset of an attribute's value in the header (npos when absent).
std::size_t attributeValue(const std::string& b, const std::string& name, const std::string& type) {
  const std::string key = name + std::string(1, '\0') + type + std::string(1, '\0');
  const std::size_t at = b.find(key, 8);
  return at == std::string::npos ? at : at + key.size() + 4;
}

void putInt32(std::string& b, std::size_t at, std::int32_t v) { std::memcpy(b.data() + at, &v, 4); }

// readMap's outcome: "" when it read the map, else the MapError's message. Any other exception
// fails the test (it would be a crash of the command).
std::string readOutcome(const std::string& path, std::int64_t budget = kDefaultMaxMapBytes) {
  try {
    const EnvMap m = readMap(path, budget);
    EXPECT_EQ(m.rgb.size(), std::size_t(m.width()) * std::size_t(m.height()) * 3) << path;
    return "";
  } catch (const MapError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": not a MapError: " << e.what();
    return e.what();
  }
}

long maxRssKiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

TEST(MapFiles, TheValidMapReads) {
  const fs::path dir = scratchDir("map_valid");
  const std::string bytes = smallMapBytes(dir);
  EXPECT_EQ(readOutcome((dir / "valid.exr").string()), "");
}

TEST(MapFiles, TruncatedAtEveryInterestingLengthIsAnErrorNamingTheFile) {
  const fs::path dir = scratchDir("map_truncated");
  for (PixelType type : {PixelType::Half, PixelType::Float}) {
    const std::string bytes = smallMapBytes(dir, type);
    const std::size_t hdr = headerEnd(bytes);
    ASSERT_GT(hdr, 100u);
    ASSERT_LT(hdr, bytes.size());
    std::vector<std::size_t> lengths = {0, 1, 4, 7, 8, 9, 20, hdr / 2, hdr - 1, hdr, hdr + 4,
                                        hdr + 8, (hdr + bytes.size()) / 2, bytes.size() - 100,
                                        bytes.size() - 1};
    for (std::size_t n : lengths) {
      const std::string path = writeBytes(dir / ("cut_" + std::to_string(n) + ".exr"), bytes.substr(0, n));
      const std::string err = readOutcome(path);
      EXPECT_NE(err, "") << "a map cut to " << n << " of " << bytes.size() << " bytes was read";
      EXPECT_EQ(err.rfind(path + ": ", 0), 0u) << n << " bytes: " << err;
    }
    // The precise message for the commonest truncations.
    const std::string empty = (dir / "cut_0.exr").string();
    EXPECT_EQ(readOutcome(empty), empty + ": not an OpenEXR file (too short)");
    const std::string inHeader = (dir / ("cut_" + std::to_string(hdr / 2) + ".exr")).string();
    EXPECT_EQ(readOutcome(inHeader), inHeader + ": truncated OpenEXR header");
  }
}

TEST(MapFiles, EveryCorruptHeaderByteIsReadOrRefusedCleanly) {
  // Each byte of the header, in turn, set to 0x00, 0xff and 0x7f: the reader either reads a
  // (different but consistent) map or throws a MapError naming the file, never anything else.
  const fs::path dir = scratchDir("map_corrupt");
  const std::string bytes = smallMapBytes(dir);
  const std::size_t hdr = headerEnd(bytes);
  const std::string path = (dir / "corrupt.exr").string();
  int refused = 0, read = 0;
  for (std::size_t i = 0; i < hdr; ++i)
    for (char v : {'\x00', '\xff', '\x7f'}) {
      if (bytes[i] == v) continue;
      std::string b = bytes;
      b[i] = v;
      writeBytes(path, b);
      const std::string err = readOutcome(path, std::int64_t(64) << 20);
      if (err.empty()) {
        ++read;
      } else {
        ++refused;
        EXPECT_EQ(err.rfind(path + ": ", 0), 0u) << "byte " << i << " = " << int(v) << ": " << err;
      }
    }
  EXPECT_GT(refused, int(hdr));  // most header bytes matter
  EXPECT_GT(read, 0);            // a few do not (the text of occ:source, say)
  // The magic number itself.
  std::string b = bytes;
  b[0] = 'X';
  writeBytes(path, b);
  EXPECT_EQ(readOutcome(path), path + ": not an OpenEXR file (bad magic number)");
}

TEST(MapFiles, CorruptPixelDataIsAnErrorNamingTheFile) {
  const fs::path dir = scratchDir("map_corrupt_pixels");
  const std::string bytes = smallMapBytes(dir);
  const std::size_t hdr = headerEnd(bytes);
  const std::string path = (dir / "pixels.exr").string();
  // The line offset table (right after the header) pointing outside the file.
  std::string b = bytes;
  for (std::size_t i = hdr; i < hdr + 8 * 4 && i < b.size(); ++i) b[i] = '\x7f';
  writeBytes(path, b);
  const std::string err = readOutcome(path);
  EXPECT_EQ(err.rfind(path + ": ", 0), 0u) << err;
  // Garbage over the compressed chunks.
  b = bytes;
  for (std::size_t i = (hdr + bytes.size()) / 2; i < bytes.size(); ++i) b[i] = char(i * 131);
  writeBytes(path, b);
  const std::string err2 = readOutcome(path);
  if (!err2.empty()) {
    EXPECT_EQ(err2.rfind(path + ": ", 0), 0u) << err2;
  }
}

TEST(MapFiles, AHeaderClaimingAHugeImageIsRefusedByTheBudgetBeforeAllocating) {
  // A 2:1 plain EXR of 16 x 8 whose data and display windows claim 200000 x 100000 texels
  // (240 GB as float RGB): refused by the budget, not by a failed allocation.
  const fs::path dir = scratchDir("map_huge");
  std::string b = smallLatLongBytes();
  for (const char* name : {"dataWindow", "displayWindow"}) {
    const std::size_t at = attributeValue(b, name, "box2i");
    ASSERT_NE(at, std::string::npos) << name;
    putInt32(b, at, 0);
    putInt32(b, at + 4, 0);
    putInt32(b, at + 8, 199999);
    putInt32(b, at + 12, 99999);
  }
  const std::string path = writeBytes(dir / "huge.exr", b);
  const MapHeader h = readMapHeader(path);
  EXPECT_EQ(h.width, 200000);
  EXPECT_EQ(h.height, 100000);
  EXPECT_EQ(h.bytesInMemory, std::int64_t(200000) * 100000 * 12);
  const long before = maxRssKiB();
  EXPECT_EQ(readOutcome(path), path + ": 200000 x 100000 texels need 228881 MiB, more than the budget of 1024 MiB");
  EXPECT_LT(maxRssKiB() - before, 64 * 1024) << "KiB of peak memory grown while refusing";
}

TEST(MapFiles, AHundredThousandSquareHeaderIsRefusedBeforeAllocating) {
  // 100000 x 100000 is not 2:1, so as a plain EXR it is refused for its shape; as an OCC map it
  // would need occ:layout attributes matching that size, which no layout has (refused as such).
  const fs::path dir = scratchDir("map_square");
  std::string b = smallLatLongBytes();
  for (const char* name : {"dataWindow", "displayWindow"}) {
    const std::size_t at = attributeValue(b, name, "box2i");
    ASSERT_NE(at, std::string::npos);
    putInt32(b, at, 0);
    putInt32(b, at + 4, 0);
    putInt32(b, at + 8, 99999);
    putInt32(b, at + 12, 99999);
  }
  const std::string path = writeBytes(dir / "square.exr", b);
  const long before = maxRssKiB();
  EXPECT_EQ(readOutcome(path), path + ": not an OCC map (no occ:layout attribute) and not a 2:1 "
                                      "equirectangular image (100000 x 100000)");
  EXPECT_LT(maxRssKiB() - before, 64 * 1024);
}

TEST(MapFiles, ASmallBudgetRefusesAnOrdinaryMap) {
  // The budget is the caller's: a node cache with 4 MiB left refuses a 6 MiB map.
  const fs::path dir = scratchDir("map_budget");
  EnvMap m = EnvMap::allocate(Layout::fromWidth(LayoutKind::LatLong, 1024, 0));  // 1024 x 512
  const std::string path = (dir / "m.exr").string();
  writeMap(m, path);  // with the guard band of every map file: 1032 x 520
  EXPECT_EQ(readOutcome(path, std::int64_t(4) << 20),
            path + ": 1032 x 520 texels need 6 MiB, more than the budget of 4 MiB");
  EXPECT_EQ(readOutcome(path, std::int64_t(7) << 20), "");
}

TEST(MapFiles, ARandomFileAndADirectoryAreErrorsNamingThem) {
  const fs::path dir = scratchDir("map_random");
  const std::string path = writeBytes(dir / "random.exr", randomBytes(4096, 3));
  EXPECT_EQ(readOutcome(path), path + ": not an OpenEXR file (bad magic number)");
  const std::string missing = (dir / "missing.exr").string();
  EXPECT_EQ(readOutcome(missing).rfind(missing + ": ", 0), 0u);
  EXPECT_EQ(readOutcome(dir.string()).rfind(dir.string() + ": ", 0), 0u);
}
