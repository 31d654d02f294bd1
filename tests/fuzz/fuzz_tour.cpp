// Fuzz target: the tour loader (engine/tour/tour.hpp). loadTour never throws for bad input, so
// any exception escaping it is a finding, as is any crash, leak or UB; every error must come back
// as a diagnostic naming the file.
#include "engine/tour/tour.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

const std::string& tempPath() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/occ_fuzz_tour_" + std::to_string(getpid()) +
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
  // Map files are not checked: the fuzzer explores the format, not the file system.
  occ::TourLoadOptions options;
  options.checkMapFiles = false;
  const occ::TourLoad load = occ::loadTour(path, options);
  for (const occ::Diagnostic& d : load.diagnostics)
    if (d.file != path || d.message.empty()) std::abort();  // every diagnostic names the file
  if (!load.ok() && load.diagnostics.empty()) std::abort();
  return 0;
}
