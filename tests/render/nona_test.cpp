// Against an established renderer: views of the three real panoramas at pitch 0 and several
// yaws, rendered by Hugin's nona straight from the equirect, by a plain latlong bilinear caster,
// and by the OCC path (convert to cross or octahedral with each filter, at the source's delta
// and at the default delta, twice the texels, then render bilinear), in dB below the PSNR the plain
// caster reaches against nona (docs/geometry.md, "latlong", gives the yaw convention; nona() below
// writes the project file: nona is LDR, so both sides compare in [0, 1]).
#include "engine/maps/convert.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/render/raycaster.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

namespace occ {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 800, kH = 600;
constexpr double kFov = 90;

// The plain caster: per pixel ray, latlong angles in double, bilinear with column wrap.
Frame plainLatLong(const EnvMap& pano, double yaw) {
  const int W = pano.width(), H = pano.height();
  Frame f;
  f.width = kW, f.height = kH;
  f.rgb.resize(kW * kH * 3);
  const Camera c{yaw, 0, kFov};
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const Vec2d ll = toLatLong(pixelRay(c, kW, kH, x + 0.5, y + 0.5));
      const double u = (ll.x / kTwoPi + 0.5) * W - 0.5, v = (0.5 - ll.y / kPi) * H - 0.5;
      const double fu = std::floor(u), fv = std::floor(v);
      const int i0 = ((int(fu) % W) + W) % W, i1 = (i0 + 1) % W;
      const int j0 = std::clamp(int(fv), 0, H - 1), j1 = std::clamp(int(fv) + 1, 0, H - 1);
      const double tx = u - fu, ty = v - fv;
      for (int k = 0; k < 3; ++k)
        f.rgb[(std::size_t(y) * kW + x) * 3 + k] =
            float((1 - ty) * ((1 - tx) * pano.texel(i0, j0)[k] + tx * pano.texel(i1, j0)[k]) +
                  ty * ((1 - tx) * pano.texel(i0, j1)[k] + tx * pano.texel(i1, j1)[k]));
    }
  return f;
}

// PSNR in [0, 1] (both clamped: nona's output is LDR).
double psnr(const Frame& a, const std::vector<float>& ref) {
  double sq = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const double d = std::clamp(double(a.rgb[k]), 0.0, 1.0) - ref[k];
    sq += d * d;
  }
  return 10 * std::log10(1.0 / (sq / double(ref.size())));
}

std::vector<float> nona(const std::string& tif, int W, int H, double yaw, const std::string& dir,
                        const std::string& tag) {
  const std::string pto = dir + "/" + tag + ".pto", out = dir + "/" + tag + "-out";
  {
    std::ofstream p(pto);
    p << "p f0 w" << kW << " h" << kH << " v" << kFov << " n\"TIFF\" E0 R0\n"
      << "m i2\n"
      << "i w" << W << " h" << H << " f4 v360 y" << -yaw
      << " p0 r0 Eb1 Eev0 Er1 Ra0 Rb0 Rc0 Rd0 Re0 Vm0 Rt1 n\"" << tif << "\"\n";
  }
  for (auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(tag + "-out", 0) == 0) fs::remove(e.path());
  const std::string cmd = "nona -m TIFF -o '" + out + "' '" + pto + "' > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return {};
  for (auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind(tag + "-out", 0) != 0) continue;
    auto in = OIIO::ImageInput::open(e.path().string());
    if (!in || in->spec().width != kW || in->spec().height != kH) return {};
    const int nc = in->spec().nchannels;
    std::vector<float> px(std::size_t(kW) * kH * nc);
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, px.data())) return {};
    std::vector<float> rgb(std::size_t(kW) * kH * 3);
    for (std::size_t i = 0; i < std::size_t(kW) * kH; ++i)
      for (int k = 0; k < 3; ++k) rgb[i * 3 + k] = px[i * nc + std::min(k, nc - 1)];
    return rgb;
  }
  return {};
}

// The conversion's choices (filter; delta: the source's and 1 / sqrt 2 of it, twice the texels,
// which is defaultDelta; layout cross and octahedral), each rendered bilinear, in dB below the
// plain caster.
struct Choice {
  ResampleFilter filter;
  double deltaScale;  // of the source's delta
  LayoutKind layout;
};

TEST(AgainstNona, OccPathAgainstThePlainCaster) {
  const std::string src = std::string(OCC_SOURCE_DIR) + "/tours/outdoors/source";
  if (std::system("command -v nona > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "nona (hugin-tools) is not installed";
  const std::string dir = std::string(OCC_TEST_TMP) + "/nona";
  fs::create_directories(dir);
  std::vector<Choice> choices;
  for (const ResampleFilter f : kAllResampleFilters)
    for (const double scale : {1.0, 1.0 / std::sqrt(2.0)})
      for (const LayoutKind k : {LayoutKind::Cross, LayoutKind::Octahedral})
        choices.push_back({f, scale, k});
  std::vector<double> worst(choices.size(), -1e9);
  int compared = 0;
  for (const char* name : {"courtyard", "city", "forest"}) {
    const std::string exr = src + "/" + name + ".exr";
    if (!fs::exists(exr)) GTEST_SKIP() << exr << " is missing (the setup script extracts it)";
    const EnvMap pano = readMap(exr);
    ASSERT_EQ(pano.layout.kind(), LayoutKind::LatLong);
    ASSERT_EQ(pano.layout.guard(), 0);
    const int W = pano.width(), H = pano.height();
    // nona's input: the panorama clamped to [0, 1] as 16-bit TIFF.
    const std::string tif = dir + "/" + name + ".tif";
    {
      std::vector<std::uint16_t> px(pano.rgb.size());
      for (std::size_t k = 0; k < px.size(); ++k)
        px[k] = std::uint16_t(std::lround(std::clamp(pano.rgb[k], 0.0f, 1.0f) * 65535.0f));
      auto out = OIIO::ImageOutput::create(tif);
      ASSERT_TRUE(out);
      ASSERT_TRUE(out->open(tif, OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::UINT16)));
      ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, px.data()));
      out->close();
    }
    std::vector<std::shared_ptr<const RenderMap>> maps;
    for (const Choice& c : choices)
      maps.push_back(RenderMap::prepare(convert(
          pano, Layout::fromDelta(c.layout, c.deltaScale * pano.layout.delta(), kRenderGuard), {},
          nullptr, c.filter)));
    std::printf("  %-10s %5s %7s", "panorama", "yaw", "plain");
    for (const Choice& c : choices)
      std::printf(" %4.4s/%3.1f/%-4.4s", resampleFilterName(c.filter), c.deltaScale,
                  std::string(layoutName(c.layout)).c_str());
    std::printf("  (dB below plain)\n");
    for (double yaw : {0.0, 75.0, -140.0, 180.0}) {
      const auto ref = nona(tif, W, H, yaw, dir, name);
      ASSERT_FALSE(ref.empty()) << "nona failed for " << name << " yaw " << yaw;
      const double pPlain = psnr(plainLatLong(pano, yaw), ref);
      EXPECT_GT(pPlain, 24.0) << name << " yaw " << yaw << ": conventions disagree with nona";
      std::printf("  %-10s %5.0f %7.2f", name, yaw, pPlain);
      for (std::size_t k = 0; k < choices.size(); ++k) {
        Frame f;
        renderFrame(*maps[k], {yaw, 0, kFov}, RenderOptions{}, kW, kH, f);
        const double below = pPlain - psnr(f, ref);
        worst[k] = std::max(worst[k], below);
        std::printf(" %15.2f", below);
      }
      std::printf("\n");
      ++compared;
    }
  }
  EXPECT_EQ(compared, 12);
  // The worst cases, also as CSV (tools/plot_filters.py draws them).
  std::printf("  worst over panoramas and yaws (dB below plain):\n");
  std::ofstream csv(dir + "/filters.csv");
  csv << "filter,delta_scale,texels,layout,worst_db\n";
  ASSERT_DOUBLE_EQ(defaultDelta(EnvMap::allocate(Layout::fromWidth(LayoutKind::LatLong, 1024, 0))),
                   kTwoPi / 1024 / std::sqrt(2.0));
  for (std::size_t k = 0; k < choices.size(); ++k) {
    const Choice& c = choices[k];
    std::printf("    %-12s delta x %.3f %-10s %5.2f\n", resampleFilterName(c.filter), c.deltaScale,
                std::string(layoutName(c.layout)).c_str(), worst[k]);
    csv << resampleFilterName(c.filter) << ',' << c.deltaScale << ','
        << 1.0 / (c.deltaScale * c.deltaScale) << ',' << layoutName(c.layout) << ',' << worst[k]
        << '\n';
    // The defaults (catmull-rom at defaultDelta, the source's over sqrt 2): 0.60 / 0.51 dB
    // measured (docs/measurements.md, "Resampling filters"); the 1 dB asked of them is asserted.
    // The former default (box at the source's delta): 5.40 / 5.01.
    if (c.filter == kDefaultResampleFilter && c.deltaScale < 1.0) {
      EXPECT_LT(worst[k], 1.0) << layoutName(c.layout);
    }
    if (c.filter == ResampleFilter::Box && c.deltaScale == 1.0) {
      EXPECT_LT(worst[k], 6.0) << layoutName(c.layout);
    }
  }
}

}  // namespace
}  // namespace occ
