// The image module (OpenImageIO, loaded on first use): PNG and RGB(A) OpenEXR files are written
// and read without it, other formats load it, and `occ --help` and `occ render` never do.
#include "engine/io/image.hpp"
#include "tests/occ_command.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include "tests/io/io_test_util.hpp"

#include <gtest/gtest.h>

#include <half.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace occ {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  return test::ioTmp(name, "module");
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// What the dynamic loader mapped into this process.
bool openImageIoMapped() {
  return slurp("/proc/self/maps").find("libOpenImageIO") != std::string::npos;
}

// Exit status of the death-test child: 0 when the module state is as expected, 1 when the flag
// is wrong, 2 when the loader's map disagrees.
int moduleState(bool expected) {
  if (imageModuleLoaded() != expected) return 1;
  if (openImageIoMapped() != expected) return 2;
  return 0;
}

// Each case runs in a fresh child process (the module, once loaded, stays).
class ImageModule : public ::testing::Test {
 protected:
  void SetUp() override { GTEST_FLAG_SET(death_test_style, "threadsafe"); }
};

TEST_F(ImageModule, PngAndExrFramesAndGoldensGoWithoutIt) {
  EXPECT_EXIT(
      {
        const std::vector<std::uint8_t> rgb8(6 * 4 * 3, 200);
        writeImage(tmp("f.png"), 6, 4, 3, rgb8.data(), "png");
        std::vector<float> rgb(6 * 4 * 3);
        for (std::size_t k = 0; k < rgb.size(); ++k) rgb[k] = 0.25f * float(k);
        writeImage(tmp("f.exr"), 6, 4, 3, rgb.data(), "openexr");
        const FloatImage back = readImage(tmp("f.exr"), 3);
        if (back.pixels != rgb) std::exit(3);
        std::exit(moduleState(false));
      },
      ::testing::ExitedWithCode(0), "");
}

TEST_F(ImageModule, OtherFormatsLoadIt) {
  EXPECT_EXIT(
      {
        const std::vector<std::uint8_t> rgb8(6 * 4 * 3, 200);
        writeImage(tmp("f.tif"), 6, 4, 3, rgb8.data());
        std::exit(moduleState(true));
      },
      ::testing::ExitedWithCode(0), "");
  EXPECT_EXIT(
      {
        const std::vector<std::uint8_t> rgb8(6 * 4 * 3, 200);
        writeImage(tmp("g.png"), 6, 4, 3, rgb8.data());
        (void)readImage(tmp("g.png"), 3);  // PNG is only written natively
        std::exit(moduleState(true));
      },
      ::testing::ExitedWithCode(0), "");
}

// A half-float file whose data window does not start at the origin, read natively: the values
// and the header's numbers as OpenImageIO gives them.
TEST(ImageNative, HalfExrWithAnOffsetDataWindow) {
  const std::string path = tmp("offset.exr");
  const int w = 5, h = 3;
  Imf::Header header(Imath::Box2i({0, 0}, {9, 9}), Imath::Box2i({2, 4}, {2 + w - 1, 4 + h - 1}));
  std::vector<half> px(std::size_t(w) * h * 4);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = half(0.5f * float(k));
  Imf::FrameBuffer fb;
  const char* names[] = {"R", "G", "B", "A"};
  char* origin = reinterpret_cast<char*>(px.data()) - (2 + 4 * w) * 4 * sizeof(half);
  for (int c = 0; c < 4; ++c) {
    header.channels().insert(names[c], Imf::Channel(Imf::HALF));
    fb.insert(names[c], Imf::Slice(Imf::HALF, origin + c * sizeof(half), 4 * sizeof(half),
                                   4 * sizeof(half) * w));
  }
  {
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }
  ImageReader r(path);
  EXPECT_EQ(r.info().width, w);
  EXPECT_EQ(r.info().height, h);
  EXPECT_EQ(r.info().channels, 4);
  EXPECT_EQ(r.info().bits, 16);
  EXPECT_FALSE(r.info().integer);
  EXPECT_TRUE(r.info().linear);
  std::vector<float> got(std::size_t(w) * h * 3);
  r.read(3, got.data());
  for (int p = 0; p < w * h; ++p)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(got[p * 3 + c], float(px[p * 4 + c])) << p << " " << c;
}

// The commands a viewer's user runs most never map OpenImageIO: the dynamic loader's own log
// (LD_DEBUG=files names every object it loads) is read back.
TEST(ImageModuleCommand, HelpAndRenderDoNotLoadOpenImageIo) {
  const std::string dir = tmp("cmd");
  fs::create_directories(dir);
  std::vector<float> pano(64 * 32 * 3);
  for (std::size_t k = 0; k < pano.size(); ++k) pano[k] = float(k % 7) * 0.1f;
  writeImage(dir + "/pano.exr", 64, 32, 3, pano.data());
  ::setenv("LD_DEBUG", "files", 1);
  const auto help = test::runOcc("--help", dir + "/help");
  const auto render = test::runOcc("render '" + dir + "/pano.exr' '" + dir + "/v.png' --size 64x40",
                                   dir + "/render");
  const std::vector<std::uint8_t> pano8(64 * 32 * 3, 90);
  writeImage(dir + "/pano8.png", 64, 32, 3, pano8.data());
  const auto convert =
      test::runOcc("convert '" + dir + "/pano8.png' '" + dir + "/m.exr'", dir + "/convert");
  ::unsetenv("LD_DEBUG");
  EXPECT_EQ(help.status, 0) << help.err;
  EXPECT_EQ(render.status, 0) << render.err;
  ASSERT_NE(help.err.find("calling init"), std::string::npos) << "no loader log: " << help.err;
  EXPECT_EQ(help.err.find("libOpenImageIO"), std::string::npos);
  EXPECT_EQ(render.err.find("libOpenImageIO"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/v.png"));
  // The check can fail: a PNG panorama is read through the module.
  EXPECT_EQ(convert.status, 0) << convert.err.substr(
      convert.err.size() > 2000 ? convert.err.size() - 2000 : 0);
  EXPECT_NE(convert.err.find("libOpenImageIO"), std::string::npos);
}

}  // namespace
}  // namespace occ
