#include "engine/render/tonemap.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

namespace occ {
namespace {

TEST(ToneMap, CurvesAtKnownPoints) {
  EXPECT_EQ(toneMapValue(0.5f, ToneMap::Clamp), 0.5f);
  EXPECT_EQ(toneMapValue(7.0f, ToneMap::Clamp), 1.0f);
  EXPECT_FLOAT_EQ(toneMapValue(1.0f, ToneMap::Reinhard), 0.5f);
  EXPECT_FLOAT_EQ(toneMapValue(3.0f, ToneMap::Reinhard), 0.75f);
  // ACES fit (Narkowicz): f(1) = 2.54 / 3.16.
  EXPECT_NEAR(toneMapValue(1.0f, ToneMap::Filmic), 2.54 / 3.16, 1e-6);
  for (ToneMap t : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Filmic}) {
    EXPECT_EQ(toneMapValue(NAN, t), 0.0f);
    EXPECT_EQ(toneMapValue(-3.0f, t), 0.0f);
    EXPECT_EQ(toneMapValue(INFINITY, t), 1.0f);
    EXPECT_EQ(toneMapValue(1e30f, t), 1.0f);
    float prev = 0;
    for (float x = 0; x < 100; x += 0.01f) {  // monotone, within [0, 1]
      const float y = toneMapValue(x, t);
      ASSERT_GE(y, prev);
      ASSERT_LE(y, 1.0f);
      prev = y;
    }
    EXPECT_EQ(parseToneMap(toneMapName(t)), t);
  }
  EXPECT_FALSE(parseToneMap("aces").has_value());
}

// What every PNG and screen output gets (kDefaultToneMap at kDefaultExposureEv): HDR highlights
// that clamp flattens to white stay apart below white, mid-tones stay near clamp's, black stays
// black and a sun still reaches white.
TEST(ToneMap, TheDefaultKeepsHighlightsApartAndMidTonesNearClamp) {
  Frame f;
  f.width = 7, f.height = 1;
  const float radiance[7] = {0.0f, 0.05f, 0.18f, 1.0f, 2.0f, 4.0f, 1e4f};
  for (float r : radiance) f.rgb.insert(f.rgb.end(), {r, r, r});
  std::vector<std::uint8_t> def, clamp;
  toneMapToSrgb8(f, kDefaultExposureEv, kDefaultToneMap, def);
  toneMapToSrgb8(f, kDefaultExposureEv, ToneMap::Clamp, clamp);
  ASSERT_EQ(def.size(), 21u);
  auto at = [](const std::vector<std::uint8_t>& v, int k) { return int(v[3 * k]); };
  for (int k = 3; k < 7; ++k) EXPECT_EQ(at(clamp, k), 255) << radiance[k];
  EXPECT_LT(at(def, 3), at(def, 4));
  EXPECT_LT(at(def, 4), at(def, 5));
  EXPECT_LT(at(def, 5), 255);  // 4 times the white of clamp is not yet white
  EXPECT_EQ(at(def, 6), 255);
  EXPECT_EQ(at(def, 0), 0);
  for (int k = 1; k <= 2; ++k)  // within 25 of 255 levels (filmic: 59 and 141 against 63 and 118)
    EXPECT_NEAR(at(def, k), at(clamp, k), 25) << radiance[k];
  for (int k = 0; k < 21; k += 3) {  // grey in, grey out
    EXPECT_EQ(def[k], def[k + 1]);
    EXPECT_EQ(def[k], def[k + 2]);
  }
}

TEST(ToneMap, SrgbEncoding) {
  EXPECT_EQ(srgbEncode(0.0), 0.0);
  EXPECT_EQ(srgbEncode(1.0), 1.0);
  EXPECT_NEAR(srgbEncode(0.5), 0.735357, 1e-6);
  EXPECT_NEAR(srgbEncode(0.002), 0.02584, 1e-6);  // the linear segment
  Frame f;
  f.width = 4, f.height = 1;
  f.rgb = {0.0f, 0.5f, 1.0f, 0.25f, 0.125f, 2.0f, NAN, -1.0f, INFINITY, 0.214f, 0.0f, 0.0f};
  std::vector<std::uint8_t> out;
  toneMapToSrgb8(f, 0.0, ToneMap::Clamp, out);
  const std::vector<std::uint8_t> want = {0, 188, 255, 137, 99, 255, 0, 0, 255, 127, 0, 0};  // 0.214 -> 127.49
  EXPECT_EQ(out, want);
  toneMapToSrgb8(f, 1.0, ToneMap::Clamp, out);  // +1 EV: 0.25 -> 0.5
  EXPECT_EQ(out[3], 188);
  // Every 8-bit value of the table is the correctly rounded encoding.
  for (int i = 0; i <= 1000; ++i) {
    Frame g;
    g.width = g.height = 1;
    const float v = i / 1000.0f;
    g.rgb = {v, v, v};
    toneMapToSrgb8(g, 0.0, ToneMap::Clamp, out);
    ASSERT_NEAR(out[0], 255.0 * srgbEncode(v), 0.5 + 1e-9) << v;
  }
}

// The vectorised, parallel loop of toneMapToSrgb8 against toneMapValue and srgbEncode one value at
// a time: bit patterns spread over every float (NaNs, Infs, denormals, negatives included) at
// EV -8, 0 and +8, in a frame large enough to take the parallel path.
TEST(ToneMap, TheFrameLoopIsTheCurveValueByValue) {
  Frame f;
  f.width = 1 << 10;
  std::vector<float> v;
  for (std::uint64_t bits = 0; bits < (std::uint64_t(1) << 32); bits += 4093) {
    const std::uint32_t b = std::uint32_t(bits);
    float x;
    std::memcpy(&x, &b, sizeof x);
    v.push_back(x);
  }
  for (float x : {0.0f, -0.0f, 1e-6f, 1e6f, 7.25f, 1e30f, INFINITY, -INFINITY, NAN, 65504.0f})
    v.push_back(x);
  v.resize((v.size() + 3 * f.width - 1) / (3 * f.width) * 3 * f.width, 0.5f);
  f.height = int(v.size() / (3 * f.width));
  f.rgb = v;
  ASSERT_GT(f.rgb.size(), 1000000u);
  std::vector<std::uint8_t> out;
  for (ToneMap t : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Filmic})
    for (double ev : {-8.0, 0.0, 8.0}) {
      toneMapToSrgb8(f, ev, t, out);
      const float scale = float(std::exp2(ev));
      int bad = 0;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const float y = toneMapValue(v[k] * scale, t);
        const int q = int(y * 65535.0f + 0.5f);
        const int want = int(std::lround(255.0 * srgbEncode(q / 65535.0)));
        if (out[k] != want && bad++ < 5)
          ADD_FAILURE() << toneMapName(t) << " EV " << ev << ": " << v[k] << " gave "
                        << int(out[k]) << ", expected " << want;
      }
      EXPECT_EQ(bad, 0) << toneMapName(t) << " EV " << ev;
    }
}

Frame testFrame() {
  Frame f;
  f.width = 5, f.height = 3;
  for (int k = 0; k < 45; ++k) f.rgb.push_back(0.01f * k * k);
  return f;
}

TEST(FrameOutput, ExrIsLinearTimesTwoToTheExposure) {
  const std::string path = std::string(OCC_TEST_TMP) + "/render_frame.exr";
  const Frame f = testFrame();
  for (double ev : {0.0, -2.0}) {
    writeFrameExr(f, ev, path);
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 5);
    EXPECT_EQ(in->spec().nchannels, 3);
    std::vector<float> px(45);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
    for (int k = 0; k < 45; ++k) EXPECT_EQ(px[k], f.rgb[k] * float(std::exp2(ev)));
  }
  for (auto& e : std::filesystem::directory_iterator(OCC_TEST_TMP))
    EXPECT_EQ(e.path().string().find("render_frame.exr.tmp"), std::string::npos);
}

TEST(FrameOutput, PngIsTheToneMappedSrgb) {
  const std::string path = std::string(OCC_TEST_TMP) + "/render_frame.png";
  const Frame f = testFrame();
  writeFramePng(f, 0.5, ToneMap::Reinhard, path);
  std::vector<std::uint8_t> want;
  toneMapToSrgb8(f, 0.5, ToneMap::Reinhard, want);
  auto in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  std::vector<std::uint8_t> got(45);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, got.data()));
  EXPECT_EQ(got, want);
}

TEST(FrameOutput, ErrorsNameTheFile) {
  const std::string bad = std::string(OCC_TEST_TMP) + "/no/such/dir/x.png";
  try {
    writeFramePng(testFrame(), 0, kDefaultToneMap, bad);
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()).rfind(bad, 0), 0u) << e.what();
  }
  Frame empty;
  EXPECT_THROW(writeFrameExr(empty, 0, std::string(OCC_TEST_TMP) + "/e.exr"),
               std::invalid_argument);
}

}  // namespace
}  // namespace occ
