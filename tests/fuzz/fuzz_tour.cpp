// Fuzz target: the tour loader (engine/tour/tour.hpp). loadTour never throws for bad input, so
// any exception escaping it is a finding, as is any crash, leak or UB; every error must come back
// as a diagnostic naming the file.
#include "engine/tour/tour.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = occ::fuzz::writeInput("tour", ".yaml", data, size);
  // Map files are not checked: the fuzzer explores the format, not the file system.
  occ::TourLoadOptions options;
  options.checkMapFiles = false;
  const occ::TourLoad load = occ::loadTour(path, options);
  for (const occ::Diagnostic& d : load.diagnostics)
    if (d.file != path || d.message.empty()) std::abort();  // every diagnostic names the file
  if (!load.ok() && load.diagnostics.empty()) std::abort();
  return 0;
}
