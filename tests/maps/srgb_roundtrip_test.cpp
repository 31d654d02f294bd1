// 8-bit sRGB is decoded to linear exactly once: a JPEG converted to a map and rendered to a PNG
// with the clamp tone map at exposure 0 gives back the JPEG's own code values (within one) on
// its smooth regions, at every level of grey and colour, with no banding added.
#include "engine/io/image.hpp"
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
