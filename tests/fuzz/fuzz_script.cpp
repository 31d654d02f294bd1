// Fuzz target: the playback-script loader (engine/play/script.hpp). loadScript never throws for
// bad input, so any exception escaping it is a finding, as is any crash, leak or UB; every error
// must come back as a diagnostic naming the script (or the tour it names).
#include "engine/play/script.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = occ::fuzz::writeInput("script", ".yaml", data, size);
  const occ::ScriptLoad load = occ::loadScript(path);
  for (const occ::Diagnostic& d : load.diagnostics)
    if (d.file.empty() || d.message.empty()) std::abort();
  if (!load.ok() && load.diagnostics.empty()) std::abort();
  return 0;
}
