// Fuzz target: the scene loader (engine/scene/scene.hpp). loadScene's only documented error is
// SceneError, whose problems each start with the file; anything else escaping is a finding.
#include "engine/scene/scene.hpp"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

const std::string& tempPath() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/occ_fuzz_scene_" + std::to_string(getpid()) +
           ".yaml";
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = tempPath();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    occ::Scene scene = occ::loadScene(path);
    (void)scene;
  } catch (const occ::SceneError& e) {
    if (e.problems().empty()) std::abort();
    for (const std::string& p : e.problems())
      if (p.rfind(path, 0) != 0) std::abort();  // every problem names the file
  }
  return 0;
}
