// The one atomic write: a failed write leaves the target and no temporary file, concurrent
// writers of one path never share a temporary file, errors name the target.
#include "engine/io/atomic_write.hpp"
#include "engine/io/image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace occ {
namespace {

namespace fs = std::filesystem;

// A fresh, empty folder for one test.
std::string scratch(const std::string& name) {
  const fs::path d = fs::path(OCC_TEST_TMP) / "io" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int filesIn(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++n;
  }
  return n;
}

TEST(AtomicWrite, AFailedWriteLeavesTheTargetAndNoTemporaryFile) {
  const std::string dir = scratch("failed");
  const std::string path = dir + "/target.exr";
  std::ofstream(path) << "old contents";
  EXPECT_THROW(writeFileAtomically(path,
                                   [](const std::string& tmp) {
                                     std::ofstream(tmp) << "partial";
                                     throw std::runtime_error("disk full");
                                   }),
               std::runtime_error);
  EXPECT_EQ(readBytes(path), "old contents");
  EXPECT_EQ(filesIn(dir), 1);
  writeFileAtomically(path, [](const std::string& tmp) { std::ofstream(tmp) << "new"; });
  EXPECT_EQ(readBytes(path), "new");
  EXPECT_EQ(filesIn(dir), 1);
}

TEST(AtomicWrite, TheTemporaryFileIsBesideTheTargetAndHidden) {
  const std::string dir = scratch("beside");
  std::string seen;
  writeFileAtomically(dir + "/a.png", [&](const std::string& tmp) {
    seen = tmp;
    EXPECT_TRUE(fs::exists(tmp));  // created (O_EXCL) before write is called
    std::ofstream(tmp) << "x";
  });
  EXPECT_EQ(fs::path(seen).parent_path(), fs::path(dir));
  EXPECT_EQ(fs::path(seen).filename().string().rfind(".a.png.tmp-", 0), 0u) << seen;
  EXPECT_FALSE(fs::exists(seen));
}

TEST(AtomicWrite, ErrorsNameTheTarget) {
  const std::string dir = scratch("errors");
  const std::string missing = dir + "/no/such/x.png";
  try {
    writeFileAtomically(missing, [](const std::string&) {});
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": directory " + dir + "/no/such does not exist");
  }
  try {
    writeFileAtomically(dir, [](const std::string&) {});
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a directory");
  }
}

// Two threads writing the same picture many times: each write gets its own temporary file, so
// none fails and the result is always one complete image (a temporary name made of the process
// id alone, as the frame writer once had, made the second rename fail).
TEST(AtomicWrite, ConcurrentWritersOfOnePathDoNotCollide) {
  const std::string dir = scratch("concurrent");
  const std::string path = dir + "/frame.png";
  const int w = 64, h = 32;
  std::vector<std::uint8_t> a(std::size_t(w) * h * 3, 40), b(std::size_t(w) * h * 3, 200);
  std::vector<std::string> errors(2);
  auto writer = [&](int k, const std::vector<std::uint8_t>& px) {
    try {
      for (int i = 0; i < 40; ++i) writeImage(path, w, h, 3, px.data(), "png");
    } catch (const std::exception& e) {
      errors[std::size_t(k)] = e.what();
    }
  };
  std::thread t0(writer, 0, std::cref(a)), t1(writer, 1, std::cref(b));
  t0.join();
  t1.join();
  EXPECT_EQ(errors[0], "");
  EXPECT_EQ(errors[1], "");
  EXPECT_EQ(filesIn(dir), 1);
  const FloatImage img = readImage(path, 3);
  ASSERT_EQ(img.pixels.size(), a.size());
  const long first = std::lround(img.pixels[0] * 255.0f);
  EXPECT_TRUE(first == 40 || first == 200) << first;
  for (float v : img.pixels) ASSERT_EQ(std::lround(v * 255.0f), first);  // one writer's, whole
}

}  // namespace
}  // namespace occ
