// Fuzz target: the scene loader (engine/scene/scene.hpp). loadScene's only documented error is
// SceneError, whose problems each start with the file; anything else escaping is a finding.
#include "engine/scene/scene.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = occ::fuzz::writeInput("scene", ".yaml", data, size);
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
