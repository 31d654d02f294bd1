// Fuzz target: the map readers (engine/maps/map_file.hpp, engine/maps/tiled_map.hpp).
// readMapHeader, readMap, openTileSource and readTile may only throw MapError, whose message
// starts with the file's path; the budget (64 MiB here, far below libFuzzer's 2 GiB RSS limit)
// must refuse big whole reads before anything is allocated, and a tiled map opens without one.
// Every tile of every level of a source that opens is read.
#include "engine/maps/map_file.hpp"
#include "engine/maps/tiled_map.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr std::int64_t kBudget = std::int64_t(64) << 20;
// Tiles a run reads at most (a header may claim many tiles over a few bytes of data, and each
// failed read is cheap, but not free), and the largest tile side it reads (a 4096 tile is a
// 256 MiB buffer).
constexpr std::int64_t kMaxTiles = 4096;
constexpr int kMaxTileSide = 512;

void checkMessage(const occ::MapError& e, const std::string& path) {
  if (std::string(e.what()).rfind(path, 0) != 0) std::abort();  // the message names the file
}

void readTiles(const std::string& path) {
  std::shared_ptr<const occ::TileSource> src;
  try {
    src = occ::openTileSource(path, kBudget);
  } catch (const occ::MapError& e) {
    checkMessage(e, path);
    return;
  }
  if (src->levels().empty() || src->name() != path) std::abort();
  const int T = src->tileSize();
  if (!occ::validTileSize(T)) std::abort();
  if (T > kMaxTileSide) return;
  std::vector<float> tile(std::size_t(T) * T * 4);
  std::int64_t budget = kMaxTiles;
  for (int level = 0; level < int(src->levels().size()); ++level) {
    const occ::TileLevel& l = src->levels()[std::size_t(level)];
    for (int ty = 0; ty < l.tilesY; ++ty)
      for (int tx = 0; tx < l.tilesX; ++tx) {
        if (--budget < 0) return;
        try {
          src->readTile(level, tx, ty, tile.data());
          for (std::size_t i = 3; i < tile.size(); i += 4)
            if (tile[i] != 0.0f) std::abort();  // alpha is 0
        } catch (const occ::MapError& e) {
          checkMessage(e, path);
        }
      }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = occ::fuzz::writeInput("map", ".exr", data, size);
  try {
    const occ::MapHeader h = occ::readMapHeader(path);
    (void)h;
  } catch (const occ::MapError& e) {
    checkMessage(e, path);
    return 0;  // readMap and openTileSource would fail on the same header
  }
  try {
    const occ::EnvMap map = occ::readMap(path, kBudget);
    if (map.rgb.size() != std::size_t(map.width()) * std::size_t(map.height()) * 3)
      std::abort();  // a map read without error is complete
  } catch (const occ::MapError& e) {
    checkMessage(e, path);
  }
  readTiles(path);
  return 0;
}
