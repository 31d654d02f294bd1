// Runs the `occ` binary of this build (OCC_BINARY) for the end-to-end tests. The test targets
// that define OCC_BINARY depend on `occ` in CMake (tests/CMakeLists.txt, occ_runs_binary), and a
// missing binary is a test failure, never a skip: these tests exist to run it.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace occ::test {

struct OccResult {
  int status = -1;  // the exit status; -1 when occ did not run or did not exit
  std::string out, err;
};

// `occ ARGS` through the shell (ARGS quoted by the caller), stdout and stderr captured to files
// in `dir` (so stderr is not a terminal).
inline OccResult runOcc(const std::string& args, const std::string& dir) {
  if (!std::filesystem::exists(OCC_BINARY)) {
    ADD_FAILURE() << "the occ binary is missing: " << OCC_BINARY
                  << " (build the occ target; the test targets depend on it)";
    return {};
  }
  std::filesystem::create_directories(dir);
  const std::string o = dir + "/stdout.txt", e = dir + "/stderr.txt";
  const std::string cmd =
      std::string("'") + OCC_BINARY + "' " + args + " >'" + o + "' 2>'" + e + "'";
  const int raw = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  };
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(o), slurp(e)};
}

}  // namespace occ::test
