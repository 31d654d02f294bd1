// Shared helpers of the maps tests: synthetic panoramas generated in code, scratch paths in
// OCC_TEST_TMP, error measures.
#pragma once

#include "engine/maps/convert.hpp"

#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>
#include <vector>

namespace occ::test {

using Radiance = std::function<Vec3d(const Vec3d&)>;

// A scratch path unique to this process and test.
inline std::string tmpPath(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::path(OCC_TEST_TMP) / "maps" /
                              (std::string(info->test_suite_name()) + "." + info->name() + "." +
                               std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Where an OpenEXR file's chunk offset tables start: after its header list.
inline std::int64_t tablesStart(const std::string& path) {
  Imf::StdIFStream is(path.c_str());
  char b[8];
  is.read(b, 8);
  std::int32_t version;
  std::memcpy(&version, b + 4, 4);
  const bool multipart = (version & 0x1000) != 0;  // else one header, no empty one after it
  for (bool more = true; more;) {
    Imf::Header h;
    h.readFrom(is, version);
    more = multipart && !h.readsNothing();
  }
  return std::int64_t(is.tellg());
}

// Every texel of a map (guard band and redundant region too) set to f of its direction.
inline EnvMap fill(const Layout& layout, const Radiance& f) {
  EnvMap m = EnvMap::allocate(layout);
  for (int j = 0; j < layout.height(); ++j)
    for (int i = 0; i < layout.width(); ++i) {
      const Vec3d v = f(layout.texelDirection(i, j));
      float* t = m.texel(i, j);
      t[0] = float(v.x);
      t[1] = float(v.y);
      t[2] = float(v.z);
    }
  return m;
}

// Smooth: a few low-order spherical harmonics, positive everywhere.
inline Vec3d smooth(const Vec3d& d) {
  const double s = 1.0 + 0.4 * d.x - 0.3 * d.y + 0.25 * d.z + 0.3 * d.x * d.y + 0.2 * (d.z * d.z - d.y * d.y);
  return {s, 0.8 * s + 0.1 * d.y, 1.2 - 0.3 * d.x};
}

// Detailed: three plane waves of angular wavelength `wavelength` radians along three axes
// (on the sphere a wave's local wavelength is at least this).
inline Radiance detailed(double wavelength) {
  const double k = kTwoPi / wavelength;
  return [k](const Vec3d& d) {
    const Vec3d a = glm::normalize(Vec3d(1, 2, 3)), b = glm::normalize(Vec3d(-2, 1, 0.5)),
                c = glm::normalize(Vec3d(0.3, -1, 2));
    const double s = 1.0 + 0.3 * std::sin(k * glm::dot(a, d)) + 0.3 * std::sin(k * glm::dot(b, d) + 1.0) +
                     0.3 * std::sin(k * glm::dot(c, d) + 2.0);
    return Vec3d(s, s, s);
  };
}

// PSNR over every texel, peak = the reference's largest value.
inline double psnr(const EnvMap& ref, const EnvMap& test) {
  double peak = 0, se = 0;
  for (std::size_t k = 0; k < ref.rgb.size(); ++k) {
    peak = std::max(peak, double(ref.rgb[k]));
    const double e = double(ref.rgb[k]) - test.rgb[k];
    se += e * e;
  }
  const double mse = se / double(ref.rgb.size());
  return 10.0 * std::log10(peak * peak / mse);
}

inline double rms(const EnvMap& a, const EnvMap& b) {
  double se = 0;
  for (std::size_t k = 0; k < a.rgb.size(); ++k) {
    const double e = double(a.rgb[k]) - b.rgb[k];
    se += e * e;
  }
  return std::sqrt(se / double(a.rgb.size()));
}

// Bilinear lookup of a map at a direction, as a renderer does (no wrap: the guard band holds
// valid texels wherever toPixel lands).
inline Vec3d lookup(const EnvMap& m, const Vec3d& d) {
  const Vec2d p = m.layout.toPixel(d);
  const double x = p.x - 0.5, y = p.y - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  Vec3d acc(0.0);
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const int i = std::clamp(x0 + a, 0, m.width() - 1), j = std::clamp(y0 + b, 0, m.height() - 1);
      const float* t = m.texel(i, j);
      acc += Vec3d(t[0], t[1], t[2]) * ((a ? fx : 1 - fx) * (b ? fy : 1 - fy));
    }
  return acc;
}

// Writes px (w x h x nch floats) as an image in the format the path's extension names, stored
// as `type`.
inline void writeImage(const std::string& path, int w, int h, int nch, OIIO::TypeDesc type,
                       const std::vector<float>& px) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, nch, type);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data())) << out->geterror();
  out->close();
}

// Expects f() to throw a one-line MapError whose message starts with the path and contains
// `what`.
template <class F>
void expectMapError(F&& f, const std::string& path, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error for " << path;
  } catch (const MapError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

}  // namespace occ::test
