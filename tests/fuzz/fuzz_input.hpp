// What every fuzz target does first: the loaders read files, so the input goes to a file of its
// own (one per process and target, in $TMPDIR or /tmp), rewritten for every run.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

namespace occ::fuzz {

// Writes data to the target's scratch file, e.g. tag "tour", extension ".yaml", and returns its
// path (the same path for every run of the process).
inline const std::string& writeInput(const char* tag, const char* extension,
                                     const std::uint8_t* data, std::size_t size) {
  static const std::string path = [&] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/occ_fuzz_" + tag + "_" +
           std::to_string(getpid()) + extension;
  }();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

}  // namespace occ::fuzz
