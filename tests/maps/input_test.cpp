// Image input (loadPanoramaOrMap): formats, sRGB linearisation, partial panoramas, and every bad
// input of the issue: one-line MapError naming the file.
#include "engine/maps/convert.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>

namespace occ {
namespace {

namespace fs = std::filesystem;

using test::writeImage;

std::vector<float> ramp(int w, int h, int nch, float scale) {
  std::vector<float> px(std::size_t(w) * h * nch);
  for (std::size_t k = 0; k < px.size(); ++k) px[k] = scale * float(k % 251) / 251.0f;
  return px;
}

void expectError(const std::string& path, const std::string& what, const PanoramaOptions& o = {}) {
  test::expectMapError([&] { loadPanoramaOrMap(path, o); }, path, what);
}

// The loader's own words come right after the path; what follows them is the library's.
void expectErrorStartingWith(const std::string& path, const std::string& words) {
  try {
    loadPanoramaOrMap(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const MapError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ": " + words, 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(Input, FloatFormatsAreReadAsLinearLatlong) {
  for (const char* ext : {"exr", "hdr", "tif"}) {
    const std::string path = test::tmpPath(std::string("pano.") + ext);
    const std::vector<float> px = ramp(64, 32, 3, 4.0f);
    writeImage(path, 64, 32, 3, OIIO::TypeDesc::FLOAT, px);
    const EnvMap m = loadPanoramaOrMap(path);
    EXPECT_EQ(m.layout.kind(), LayoutKind::LatLong) << ext;
    EXPECT_EQ(m.layout.guard(), 0);
    EXPECT_EQ(m.width(), 64);
    EXPECT_EQ(m.height(), 32);
    EXPECT_EQ(m.meta.source, std::string("pano.") + ext);
    const double tol = std::string(ext) == "hdr" ? 0.02 : 1e-6;  // RGBE keeps 8 bits of mantissa
    for (std::size_t k = 0; k < px.size(); k += 7) ASSERT_NEAR(m.rgb[k], px[k], tol * (1 + px[k])) << ext << " " << k;
  }
}

TEST(Input, EightBitIsLinearisedFromSrgbAndGreyBecomesRgb) {
  const std::string png = test::tmpPath("pano.png");
  writeImage(png, 64, 32, 3, OIIO::TypeDesc::UINT8, std::vector<float>(64 * 32 * 3, 128.0f / 255.0f));
  EXPECT_NEAR(loadPanoramaOrMap(png).texel(5, 5)[1], 0.21586, 1e-4);  // ((128/255+0.055)/1.055)^2.4
  const std::string jpg = test::tmpPath("grey.jpg");
  writeImage(jpg, 64, 32, 1, OIIO::TypeDesc::UINT8, std::vector<float>(64 * 32, 1.0f));
  const EnvMap g = loadPanoramaOrMap(jpg);
  EXPECT_NEAR(g.texel(5, 5)[0], 1.0, 0.01);
  EXPECT_EQ(g.texel(5, 5)[0], g.texel(5, 5)[2]);
}

TEST(Input, AnOccMapIsReadAsStored) {
  EnvMap m = test::fill(Layout::fromDelta(LayoutKind::Clover, 0.05), test::smooth);
  m.meta.pixelType = PixelType::Float;
  m.meta.source = "origin.hdr";
  const std::string path = test::tmpPath("clover.exr");
  writeMap(m, path);
  const EnvMap r = loadPanoramaOrMap(path);
  EXPECT_EQ(r.layout, m.layout);
  EXPECT_EQ(r.rgb, m.rgb);
  EXPECT_EQ(r.meta.source, "origin.hdr");
  PanoramaOptions partial;
  partial.hfovDeg = 90;
  expectError(path, "--hfov", partial);
}

TEST(Input, PartialPanoramaIsPlacedCentredOnForward) {
  const std::string path = test::tmpPath("partial.exr");
  writeImage(path, 90, 40, 3, OIIO::TypeDesc::FLOAT, std::vector<float>(90 * 40 * 3, 3.0f));  // 90 x 40 degrees
  expectError(path, "not a 2:1");
  PanoramaOptions o;
  o.hfovDeg = 90;
  const EnvMap m = loadPanoramaOrMap(path, o);
  EXPECT_EQ(m.width(), 360);  // one degree a texel, as the partial image
  EXPECT_EQ(m.height(), 180);
  auto at = [&](const Vec3d& d) {
    const Vec2d p = m.layout.toPixel(d);
    return m.texel(int(p.x), int(p.y))[0];
  };
  EXPECT_FLOAT_EQ(at(kForward), 3.0f);
  EXPECT_FLOAT_EQ(at(viewDirection(degToRad(40), degToRad(15))), 3.0f);
  EXPECT_FLOAT_EQ(at(viewDirection(degToRad(-40), degToRad(-15))), 3.0f);
  EXPECT_FLOAT_EQ(at(-kForward), 0.0f);
  EXPECT_FLOAT_EQ(at(viewDirection(degToRad(50), 0)), 0.0f);
  EXPECT_FLOAT_EQ(at(viewDirection(0, degToRad(25))), 0.0f);
  PanoramaOptions both;
  both.hfovDeg = 90;
  both.vfovDeg = 80;  // non-square texels: stretched vertically
  const EnvMap s = loadPanoramaOrMap(path, both);
  const Vec2d p = s.layout.toPixel(viewDirection(0, degToRad(35)));
  EXPECT_FLOAT_EQ(s.texel(int(p.x), int(p.y))[0], 3.0f);
}

TEST(Input, EveryBadInputIsAOneLineErrorNamingTheFile) {
  expectError(test::tmpPath("missing.exr"), "no such file");
  expectError(fs::path(test::tmpPath("x")).parent_path().string(), "directory");
  const std::string empty = test::tmpPath("empty.exr");
  std::ofstream{empty};
  expectError(empty, "empty");
  const std::string junk = test::tmpPath("junk.png");
  std::ofstream(junk) << "not an image at all, just text";
  expectError(junk, "cannot read image");
  const std::string square = test::tmpPath("square.exr");
  writeImage(square, 32, 32, 3, OIIO::TypeDesc::FLOAT, ramp(32, 32, 3, 1.0f));
  expectError(square, "not a 2:1");
  const std::string odd = test::tmpPath("odd.exr");
  writeImage(odd, 65, 32, 3, OIIO::TypeDesc::FLOAT, ramp(65, 32, 3, 1.0f));
  expectError(odd, "not a 2:1");
  const std::string zero = test::tmpPath("zero.ppm");
  std::ofstream(zero) << "P6\n0 0\n255\n";
  try {
    loadPanoramaOrMap(zero);
    ADD_FAILURE() << "no error for " << zero;
  } catch (const MapError& e) {
    EXPECT_EQ(std::string(e.what()), zero + ": zero-size image");
  }
  // Truncated files of every format: the header already fails (cannot read image), or the pixels
  // do (the library reports a read error, or reports it only after the read).
  const std::string header = "cannot read image: ";
  const std::string pixels = "cannot read pixels (truncated or corrupt file): ";
  const std::string after = "truncated or corrupt file: ";
  const std::map<std::string, std::array<std::string, 3>> cutMessage = {
      {"exr", {pixels, pixels, pixels}},
      {"png", {pixels, pixels, pixels}},
      {"jpg", {after, after, after}},
      {"hdr", {pixels, pixels, pixels}},
      {"tif", {header, after, after}}};
  for (const char* ext : {"exr", "png", "jpg", "hdr", "tif"}) {
    const std::string whole = test::tmpPath(std::string("whole.") + ext);
    const bool fl = std::string(ext) == "exr" || std::string(ext) == "hdr";
    writeImage(whole, 256, 128, 3, fl ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8, ramp(256, 128, 3, 0.9f));
    std::ifstream in(whole, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const double keeps[] = {0.05, 0.5, 0.95};
    for (int k = 0; k < 3; ++k) {
      const double keep = keeps[k];
      const std::string cut = test::tmpPath("cut" + std::to_string(int(keep * 100)) + "." + ext);
      std::ofstream(cut, std::ios::binary) << bytes.substr(0, std::size_t(keep * double(bytes.size())));
      expectErrorStartingWith(cut, cutMessage.at(ext)[k]);
    }
  }
  // Beyond the memory budget, before reading pixels.
  const std::string big = test::tmpPath("big.exr");
  writeImage(big, 256, 128, 3, OIIO::TypeDesc::FLOAT, ramp(256, 128, 3, 1.0f));
  PanoramaOptions small;
  small.maxBytes = 1000;
  expectError(big, "budget", small);
}

TEST(Input, NaNAndNegativesAreNotErrors) {
  const std::string path = test::tmpPath("special.exr");
  std::vector<float> px = ramp(64, 32, 3, 1.0f);
  px[0] = std::numeric_limits<float>::quiet_NaN();
  px[4] = -std::numeric_limits<float>::infinity();
  px[8] = -0.003f;
  writeImage(path, 64, 32, 3, OIIO::TypeDesc::FLOAT, px);
  EnvMap m = loadPanoramaOrMap(path);
  const TexelCounts c = sanitizeTexels(m);
  EXPECT_EQ(c.nan, 1);
  EXPECT_EQ(c.inf, 1);
  EXPECT_EQ(c.negative, 1);
}

}  // namespace
}  // namespace occ

// OpenImageIO 2.4 leaks its error string (93 bytes) when ImageInput::geterror() reports a
// truncated file; LeakSanitizer would fail the sanitizer build on it. Only that frame is muted.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:OpenImageIO_v2_4::ImageInput::geterror\n";
}
