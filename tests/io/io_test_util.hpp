// Helpers shared by the io module's tests.
#pragma once

#include <filesystem>
#include <string>

namespace occ::test {

// A path for `name` in the io tests' scratch folder (OCC_TEST_TMP/io/SUB), which is created.
inline std::string ioTmp(const std::string& name, const std::string& sub = "") {
  const std::filesystem::path d = std::filesystem::path(OCC_TEST_TMP) / "io" / sub;
  std::filesystem::create_directories(d);
  return (d / name).string();
}

}  // namespace occ::test
