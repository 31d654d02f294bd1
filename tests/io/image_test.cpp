// The one image reader and writer: round trips of 8-bit and float pictures, what the header
// says, and errors that start with the path.
#include "engine/io/image.hpp"
#include "engine/io/path.hpp"

#include "tests/io/io_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace occ {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  return test::ioTmp(name);
}

TEST(Image, FloatExrRoundTripsExactly) {
  const std::string path = tmp("round.exr");
  std::vector<float> px(5 * 3 * 3);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = 0.37f * float(k) - 2.0f;
  writeImage(path, 5, 3, 3, px.data());  // format from the extension
  ImageReader r(path);
  EXPECT_EQ(r.info().width, 5);
  EXPECT_EQ(r.info().height, 3);
  EXPECT_EQ(r.info().channels, 3);
  EXPECT_FALSE(r.info().integer);
  EXPECT_FALSE(r.info().uint8);
  std::vector<float> got(px.size());
  r.read(3, got.data());
  EXPECT_EQ(got, px);
}

TEST(Image, EightBitPngRoundTripsAndSaysSo) {
  const std::string path = tmp("round.png");
  std::vector<std::uint8_t> px(4 * 2 * 3);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = std::uint8_t(k * 10);
  writeImage(path, 4, 2, 3, px.data());
  const FloatImage img = readImage(path, 3);
  EXPECT_EQ(img.width, 4);
  EXPECT_EQ(img.height, 2);
  ASSERT_EQ(img.pixels.size(), px.size());
  for (std::size_t k = 0; k < px.size(); ++k) EXPECT_EQ(std::lround(img.pixels[k] * 255.0f), px[k]);
  ImageReader r(path);
  EXPECT_TRUE(r.info().integer);
  EXPECT_TRUE(r.info().uint8);
  EXPECT_FALSE(r.info().linear);
}

TEST(Image, AnExplicitFormatWinsOverTheExtension) {
  const std::string path = tmp("named.dat");
  const std::vector<std::uint8_t> px(2 * 2 * 3, 9);
  writeImage(path, 2, 2, 3, px.data(), "png");
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

TEST(Image, ErrorsStartWithThePath) {
  const std::string junk = tmp("junk.png");
  std::ofstream(junk) << "not an image";
  try {
    ImageReader r(junk);
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(junk + ": cannot read image: ", 0), 0u) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  const std::string grey = tmp("grey.png");
  const std::vector<std::uint8_t> px(3 * 3, 1);
  writeImage(grey, 3, 3, 1, px.data());
  try {
    readImage(grey, 3);
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), grey + ": has 1 channels, expected 3");
  }
  const std::string nowhere = tmp("no/such/dir/x.exr");
  const std::vector<float> f(3, 1.0f);
  try {
    writeImage(nowhere, 1, 1, 3, f.data());
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(nowhere + ": ", 0), 0u) << e.what();
  }
}

TEST(Image, ATruncatedFileIsAnErrorNamingIt) {
  const std::string full = tmp("whole.exr"), cut = tmp("cut.exr");
  std::vector<float> px(64 * 64 * 3);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = float(k % 97) / 7.0f;
  writeImage(full, 64, 64, 3, px.data());
  {
    std::ifstream in(full, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  try {
    readImage(cut, 3);
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(cut + ": ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace occ
