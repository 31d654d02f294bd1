// Shared helpers of the robustness tests: scratch files under OCC_TEST_TMP, hostile YAML
// generators, and the FILE:LINE:COLUMN check every loader's first error must pass.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <vector>

namespace occ::robustness {

namespace fs = std::filesystem;

// A fresh scratch folder for one test, under OCC_TEST_TMP (never beside a file of the repository).
inline fs::path scratchDir(const std::string& name) {
  const fs::path d = fs::path(OCC_TEST_TMP) / "robustness" / name;
  std::error_code ec;
  fs::remove_all(d, ec);
  fs::create_directories(d);
  return d;
}

inline std::string writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  EXPECT_TRUE(out.good()) << path;
  return path.string();
}

inline std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The hostile inputs of docs/robustness.md, by name. Line and column of the expected first error
// are in the tests, next to the loader they are fed to.
inline std::string nestedFlowSequences(int depth) { return std::string(std::size_t(depth), '['); }
inline std::string nestedFlowMaps(int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "{a: ";
  return s;
}
// `- ` nested by indentation, one level a line.
inline std::string nestedBlockSequences(int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += std::string(std::size_t(i) * 2, ' ') + "-\n";
  return s;
}
// Billion laughs: ten anchors, each a list of ten aliases of the previous one (10^9 leaves if
// expanded), used as the value of `key` at the end.
inline std::string aliasBomb(const std::string& prefix, const std::string& key) {
  std::string s = prefix + "a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i < 10; ++i) {
    // Appended piece by piece: `"*a" + std::to_string(...)` trips GCC 12's -Wrestrict false
    // positive (https://gcc.gnu.org/bugzilla/show_bug.cgi?id=105329).
    std::string p = "*a";
    p += std::to_string(i - 1);
    s += 'a';
    s += std::to_string(i);
    s += ": &a";
    s += std::to_string(i);
    s += " [";
    for (int j = 0; j < 10; ++j) s += (j ? ", " : "") + p;
    s += "]\n";
  }
  s += key + ": *a9\n";
  return s;
}
inline std::string randomBytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = char(rng() & 0xff);
  return s;
}
inline std::string longString(std::size_t n) { return std::string(n, 'x'); }

// "FILE:LINE:COLUMN: " with positive line and column, at the start of `message`.
inline ::testing::AssertionResult startsWithPlace(const std::string& message, const std::string& file,
                                                  int line, int column) {
  const std::string want = file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  if (message.rfind(want, 0) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "expected a message starting with '" << want
                                       << "', got '" << message.substr(0, 300) << "'";
}

// Wall time of f(), seconds.
template <class F>
double secondsOf(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The regression inputs the fuzzers found (or that were made for them):
// tests/fuzz/regressions/<target>/.
inline std::vector<fs::path> regressionInputs(const std::string& target) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(OCC_SOURCE_DIR) / "tests" / "fuzz" / "regressions" / target;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace occ::robustness
