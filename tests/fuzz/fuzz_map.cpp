// Fuzz target: the map reader (engine/maps/map_file.hpp). readMapHeader and readMap may only
// throw MapError, whose message starts with the file's path; the budget (64 MiB here, far below
// libFuzzer's 2 GiB RSS limit) must refuse big headers before anything is allocated.
#include "engine/maps/map_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

constexpr std::int64_t kBudget = std::int64_t(64) << 20;

void checkMessage(const occ::MapError& e, const std::string& path) {
  if (std::string(e.what()).rfind(path, 0) != 0) std::abort();  // the message names the file
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = occ::fuzz::writeInput("map", ".exr", data, size);
  try {
    const occ::MapHeader h = occ::readMapHeader(path);
    (void)h;
  } catch (const occ::MapError& e) {
    checkMessage(e, path);
    return 0;  // readMap would fail on the same header
  }
  try {
    const occ::EnvMap map = occ::readMap(path, kBudget);
    if (map.rgb.size() != std::size_t(map.width()) * std::size_t(map.height()) * 3)
      std::abort();  // a map read without error is complete
  } catch (const occ::MapError& e) {
    checkMessage(e, path);
  }
  return 0;
}
