// Photographs through `occ convert`, end to end. Their metadata: JPEGs whose GPano XMP packet
// the test writes through OpenImageIO's metadata API (engine/io writeImage's attributes),
// converted, and the map checked numerically: a bright disc lands where the pose or the cropped
// area puts it, the heading is stored, the options override the photo, `occ info` reports what
// was applied, and malformed fields warn and keep the default. Their values: 8-bit sRGB is
// decoded to linear exactly once, so a JPEG converted to a map and rendered to a PNG with the
// clamp tone map at exposure 0 gives back the JPEG's own code values (within one) on its
// smooth regions, at every level, with no banding added.
#include "engine/io/image.hpp"
#include "engine/maps/map_file.hpp"
#include "tests/maps/maps_test_util.hpp"
#include "tests/occ_command.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace occ {
namespace {

namespace fs = std::filesystem;

test::OccResult occ(const std::string& args) {
  return test::runOcc(args, fs::path(test::tmpPath("stdout.txt")).parent_path().string());
}

std::string q(const std::string& s) {
  return "'" + s + "'";
}

constexpr std::uint8_t kBackground = 60, kDisc = 255;
constexpr double kDiscRadiusDeg = 4.0;

// An 8-bit equirectangular photo of hfov x vfov degrees (centred on its own forward), grey with
// a white disc around the photo's direction (yaw, pitch), with the GPano fields given.
std::string photo(const std::string& name, int w, int h, double hfov, double vfov, double yaw,
                  double pitch, const ImageAttributes& gpano) {
  const Vec3d feature = viewDirection(degToRad(yaw), degToRad(pitch));
  std::vector<std::uint8_t> px(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double a = ((x + 0.5) / w - 0.5) * hfov, b = (0.5 - (y + 0.5) / h) * vfov;
      const double angle = std::acos(
          std::clamp(glm::dot(viewDirection(degToRad(a), degToRad(b)), feature), -1.0, 1.0));
      const std::uint8_t v = radToDeg(angle) < kDiscRadiusDeg ? kDisc : kBackground;
      for (int c = 0; c < 3; ++c) px[(std::size_t(y) * w + x) * 3 + c] = v;
    }
  const std::string path = test::tmpPath(name);
  ImageAttributes attrs = {{"GPano:ProjectionType", "equirectangular"}};
  attrs.insert(attrs.end(), gpano.begin(), gpano.end());
  writeImage(path, w, h, 3, px.data(), {}, attrs);
  return path;
}

// The disc's centre in a map: the mean direction of its bright texels.
Vec3d discCentre(const EnvMap& m) {
  Vec3d sum(0.0);
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i)
      if (m.layout.used(i, j) && m.texel(i, j)[1] > 0.5f) sum += m.layout.texelDirection(i, j);
  return glm::length(sum) > 0 ? glm::normalize(sum) : Vec3d(0.0);
}

double degreesBetween(const Vec3d& a, const Vec3d& b) {
  return radToDeg(std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)));
}

EnvMap convertPhoto(const std::string& in, const std::string& extra, std::string* out = nullptr) {
  const std::string map = in + ".exr";
  const test::OccResult r =
      occ("convert " + q(in) + " " + q(map) + " --layout cross --pixel-type float " + extra);
  EXPECT_EQ(r.status, 0) << r.err;
  if (out) *out = r.out;
  return readMap(map);
}

TEST(PhotoPose, GPanoPitchAndRollLevelTheHorizon) {
  // The camera pitched up 20 and rolled 10 degrees; the disc 30 degrees above the photo's centre.
  const std::string in = photo("pose.jpg", 512, 256, 360, 180, 0, 30,
                               {{"GPano:PosePitchDegrees", "20"},
                                {"GPano:PoseRollDegrees", "10"},
                                {"GPano:PoseHeadingDegrees", "75"}});
  std::string said;
  const EnvMap m = convertPhoto(in, "", &said);
  EXPECT_NE(said.find("heading 75 deg"), std::string::npos) << said;
  EXPECT_NE(said.find("horizon levelled (pitch 20, roll 10 deg)"), std::string::npos) << said;
  // The levelled direction of the photo's direction p is R^T p (R: levelled -> photo).
  const Mat3d r = horizonRotation(degToRad(20.0), degToRad(10.0));
  const Vec3d want = glm::transpose(r) * viewDirection(0.0, degToRad(30.0));
  EXPECT_LT(degreesBetween(discCentre(m), want), 0.5);
  // In words: pitched up, the disc is higher than in the photo; rolled (the horizon turned
  // counterclockwise in the image), a point above the centre is to the right.
  const Vec3d c = discCentre(m);
  EXPECT_GT(radToDeg(std::asin(c.y)), 45.0);
  EXPECT_GT(c.x, 0.05);
  const MapHeader h = readMapHeader(in + ".exr");
  ASSERT_TRUE(h.meta.headingDeg);
  EXPECT_DOUBLE_EQ(*h.meta.headingDeg, 75.0);
  EXPECT_DOUBLE_EQ(h.meta.horizonPitchDeg, 20.0);
  EXPECT_DOUBLE_EQ(h.meta.horizonRollDeg, 10.0);
  EXPECT_FALSE(h.meta.covered);
  // `occ info` says what was applied.
  const test::OccResult info = occ("info " + q(in + ".exr"));
  EXPECT_NE(info.out.find("heading      75 deg"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("pitch 20 deg and roll 10 deg undone"), std::string::npos) << info.out;
  const test::OccResult json = occ("info --json " + q(in + ".exr"));
  EXPECT_NE(json.out.find("\"heading\": 75, \"horizon_pitch\": 20, \"horizon_roll\": 10, "
                          "\"covered\": null"),
            std::string::npos)
      << json.out;
}

TEST(PhotoPose, OptionsOverrideAndSupplyThePose) {
  const std::string in =
      photo("override.jpg", 512, 256, 360, 180, 0, 0,
            {{"GPano:PosePitchDegrees", "20"}, {"GPano:PoseHeadingDegrees", "75"}});
  // --horizon-pitch 0 undoes nothing: the disc stays at the centre; --heading replaces GPano's.
  const EnvMap m = convertPhoto(in, "--horizon-pitch 0 --heading -30");
  EXPECT_LT(degreesBetween(discCentre(m), kForward), 0.5);
  const MapHeader h = readMapHeader(in + ".exr");
  ASSERT_TRUE(h.meta.headingDeg);
  EXPECT_DOUBLE_EQ(*h.meta.headingDeg, 330.0);
  EXPECT_DOUBLE_EQ(h.meta.horizonPitchDeg, 0.0);
  // A photo without metadata, corrected by the options alone: pitched up 15 degrees.
  const std::string plain = photo("plain.jpg", 512, 256, 360, 180, 0, 0, {});
  const EnvMap p = convertPhoto(plain, "--horizon-pitch 15");
  EXPECT_LT(degreesBetween(discCentre(p), viewDirection(0.0, degToRad(15.0))), 0.5);
  EXPECT_FALSE(readMapHeader(plain + ".exr").meta.headingDeg);
}

TEST(PhotoPose, ACroppedAreaIsPlacedWhereItBelongs) {
  // 90 x 45 degrees of a 1024 x 512 canvas, left 640 and top 128: centred at yaw 90, pitch
  // 22.5. The disc at the crop's centre.
  const std::string in = photo("crop.jpg", 256, 128, 90, 45, 0, 0,
                               {{"GPano:FullPanoWidthPixels", "1024"},
                                {"GPano:FullPanoHeightPixels", "512"},
                                {"GPano:CroppedAreaImageWidthPixels", "256"},
                                {"GPano:CroppedAreaImageHeightPixels", "128"},
                                {"GPano:CroppedAreaLeftPixels", "640"},
                                {"GPano:CroppedAreaTopPixels", "128"}});
  const EnvMap m = convertPhoto(in, "");
  EXPECT_LT(degreesBetween(discCentre(m), viewDirection(degToRad(90.0), degToRad(22.5))), 0.5);
  auto at = [&](double yaw, double pitch) {
    const Vec2d p = m.layout.toPixel(viewDirection(degToRad(yaw), degToRad(pitch)));
    return m.texel(int(p.x), int(p.y))[1];
  };
  EXPECT_NEAR(at(70, 10), std::pow((60 / 255.0 + 0.055) / 1.055, 2.4), 1e-3);  // the grey
  EXPECT_EQ(at(-90, 22.5), 0.0f);                                              // the rest is black
  EXPECT_EQ(at(90, -10), 0.0f);
  EXPECT_EQ(at(90, 50), 0.0f);
  const MapHeader h = readMapHeader(in + ".exr");
  ASSERT_TRUE(h.meta.covered);
  EXPECT_DOUBLE_EQ(h.meta.covered->yawFrom, 45.0);
  EXPECT_DOUBLE_EQ(h.meta.covered->yawTo, 135.0);
  EXPECT_DOUBLE_EQ(h.meta.covered->pitchFrom, 0.0);
  EXPECT_DOUBLE_EQ(h.meta.covered->pitchTo, 45.0);
  // A quarter turn times (sin 45 - sin 0), of 4 pi: 8.84 % covered.
  const test::OccResult info = occ("info " + q(in + ".exr"));
  EXPECT_NE(info.out.find("covered      yaw 45 .. 135 deg, pitch 0 .. 45 deg of the photograph "
                          "(8.8 % of the sphere; the other 91.2 % is black, unused)"),
            std::string::npos)
      << info.out;
  const test::OccResult json = occ("info --json " + q(in + ".exr"));
  EXPECT_NE(json.out.find("\"covered\": {\"yaw\": [45, 135], \"pitch\": [0, 45], \"fraction\": "
                          "0.0883883476"),
            std::string::npos)
      << json.out;
}

TEST(PhotoPose, MalformedFieldsWarnAndConvertWithTheDefault) {
  const std::string in = photo("bad.jpg", 512, 256, 360, 180, 0, 0,
                               {{"GPano:PosePitchDegrees", "abc"},
                                {"GPano:PoseRollDegrees", "400"},
                                {"GPano:FullPanoWidthPixels", "1024"}});
  std::string said;
  const EnvMap m = convertPhoto(in, "", &said);
  EXPECT_NE(said.find("GPano:PosePitchDegrees: \"abc\" is not a number; ignored"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("GPano:PoseRollDegrees: 400 is outside [-180, 180]; ignored"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("GPano:CroppedArea"), std::string::npos) << said;
  EXPECT_LT(degreesBetween(discCentre(m), kForward), 0.5);
  const MapHeader h = readMapHeader(in + ".exr");
  EXPECT_FALSE(h.meta.headingDeg);
  EXPECT_DOUBLE_EQ(h.meta.horizonPitchDeg, 0.0);
  EXPECT_FALSE(h.meta.covered);
}

std::vector<float> readAll(const std::string& path, int& w, int& h) {
  ImageReader in(path);
  w = in.info().width, h = in.info().height;
  std::vector<float> px(std::size_t(w) * h * 3);
  in.read(3, px.data());
  return px;
}

TEST(SrgbRoundTrip, JpegToMapToPngKeepsTheCodeValues) {
  // 1024 x 512 in flat 32 x 32 blocks (aligned with JPEG's 8 x 8 blocks, so that each is
  // flat once decoded too: on a gradient JPEG's own noise is +-2 code values), every code value
  // 0..255 in red and green, and 256 more in blue.
  const int W = 1024, H = 512, B = 32;
  std::vector<std::uint8_t> px(std::size_t(W) * H * 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int k = (y / B) * (W / B) + x / B;
      const int c[3] = {k % 256, 255 - k % 256, (k * 37 + k / 256) % 256};
      for (int ch = 0; ch < 3; ++ch) px[(std::size_t(y) * W + x) * 3 + ch] = std::uint8_t(c[ch]);
    }
  const std::string jpg = test::tmpPath("roundtrip.jpg"), map = test::tmpPath("roundtrip.exr"),
                    png = test::tmpPath("roundtrip.png");
  writeImage(jpg, W, H, 3, px.data(), {},
             {{"Compression", "jpeg:100"}, {"jpeg:subsampling", "4:4:4"}});
  ASSERT_EQ(occ("convert " + q(jpg) + " " + q(map)).status, 0);
  int w = 0, h = 0;
  const std::vector<float> src = readAll(jpg, w, h);  // the JPEG as decoded: the reference
  auto code = [&](int i, int j, int c) {
    return int(std::lround(src[(std::size_t(j) * w + i) * 3 + c] * 255.0));
  };
  // Views round the horizon and up and down: 90 degrees, 400 x 400 (each pixel's footprint a
  // few texels at most).
  int worst = 0;
  std::int64_t n = 0, exact = 0;
  std::vector<bool> levelSeen(256 * 3, false);
  for (const auto& [yaw, pitch] : {std::pair{0, 0}, std::pair{90, 0}, std::pair{-135, 0},
                                   std::pair{30, 40}, std::pair{-60, -40}}) {
    ASSERT_EQ(occ("render " + q(map) + " " + q(png) + " --size 400x400 --fov 90 --yaw " +
                  std::to_string(yaw) + " --pitch " + std::to_string(pitch) +
                  " --tonemap clamp --exposure 0")
                  .status,
              0);
    int pw = 0, ph = 0;
    const std::vector<float> out = readAll(png, pw, ph);
    const ViewBasis b = viewBasis(degToRad(yaw), degToRad(pitch));
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < pw; ++x) {
        const double sx = (2.0 * (x + 0.5) / pw - 1.0), sy = (1.0 - 2.0 * (y + 0.5) / ph);
        const Vec3d d = glm::normalize(b.forward + b.right * sx + b.up * sy);
        const Vec2d ll = toLatLong(d);
        if (std::abs(ll.y) > degToRad(55.0)) continue;  // texels much wider than the source's
        const int i = int((ll.x / kTwoPi + 0.5) * W), j = int((0.5 - ll.y / kPi) * H);
        if (i < 3 || i >= W - 3 || j < 3 || j >= H - 3) continue;
        // Smooth: the decoded JPEG is flat over 7 x 7 texels around the direction.
        bool flat = true;
        for (int jj = j - 3; jj <= j + 3 && flat; ++jj)
          for (int ii = i - 3; ii <= i + 3 && flat; ++ii)
            for (int c = 0; c < 3; ++c) flat = flat && code(ii, jj, c) == code(i, j, c);
        if (!flat) continue;
        for (int c = 0; c < 3; ++c) {
          const int got = int(std::lround(out[(std::size_t(y) * pw + x) * 3 + c] * 255.0));
          const int e = std::abs(got - code(i, j, c));
          worst = std::max(worst, e);
          exact += e == 0, ++n;
          levelSeen[std::size_t(c * 256 + code(i, j, c))] = true;
        }
      }
  }
  ASSERT_GT(n, 500'000);
  EXPECT_GT(std::count(levelSeen.begin(), levelSeen.end(), true), 500);  // most code values
  EXPECT_LE(worst, 1) << "code values";
  EXPECT_GT(double(exact) / double(n), 0.99);
}

}  // namespace
}  // namespace occ
