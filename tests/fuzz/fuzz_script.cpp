// Fuzz target: the playback-script loader (engine/play/script.hpp). loadScript never throws for
// bad input, so any exception escaping it is a finding, as is any crash, leak or UB; every error
// must come back as a diagnostic naming the script (or the tour it names).
#include "engine/play/script.hpp"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

const std::string& tempPath() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/occ_fuzz_script_" + std::to_string(getpid()) +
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
  const occ::ScriptLoad load = occ::loadScript(path);
  for (const occ::Diagnostic& d : load.diagnostics)
    if (d.file.empty() || d.message.empty()) std::abort();
  if (!load.ok() && load.diagnostics.empty()) std::abort();
  return 0;
}
