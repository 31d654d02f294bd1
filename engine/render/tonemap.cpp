#include "engine/render/tonemap.hpp"

#include "engine/io/image.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace occ {

std::string_view toneMapName(ToneMap t) {
  switch (t) {
    case ToneMap::Clamp: return "clamp";
    case ToneMap::Reinhard: return "reinhard";
    case ToneMap::Filmic: return "filmic";
  }
  return "filmic";
}

std::optional<ToneMap> parseToneMap(std::string_view name) {
  for (ToneMap t : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Filmic})
    if (toneMapName(t) == name) return t;
  return std::nullopt;
}

float toneMapValue(float x, ToneMap t) {
  if (!(x > 0.0f)) return 0.0f;  // also NaN
  switch (t) {
    case ToneMap::Clamp:
      return std::min(x, 1.0f);
    case ToneMap::Reinhard:
      return std::isinf(x) ? 1.0f : x / (1.0f + x);
    case ToneMap::Filmic: {
      if (x > 1e6f) return 1.0f;  // the rational curve's limit is 2.51 / 2.43 > 1: clamped anyway
      const float y = x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f);
      return std::clamp(y, 0.0f, 1.0f);
    }
  }
  return 0.0f;
}

double srgbEncode(double c) {
  if (!(c > 0.0)) return 0.0;
  if (c >= 1.0) return 1.0;
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

namespace {

// sRGB encoding of a tone-mapped value in [0, 1] quantised to 16 bits: the steepest part of the
// curve (slope 12.92 near 0) moves at most 12.92 * 255 / 65535 = 0.05 of an 8-bit step between
// neighbouring entries, so the table is exact to the nearest 8-bit value but for rare ties.
constexpr int kLutSize = 65536;
const std::array<std::uint8_t, kLutSize>& srgbLut() {
  static const auto lut = [] {
    std::array<std::uint8_t, kLutSize> t{};
    for (int i = 0; i < kLutSize; ++i)
      t[i] = std::uint8_t(std::lround(255.0 * srgbEncode(double(i) / (kLutSize - 1))));
    return t;
  }();
  return lut;
}

template <ToneMap T>
void toneMapLoop(const float* in, std::size_t n, float scale, std::uint8_t* out) {
  const auto& lut = srgbLut();
  for (std::size_t k = 0; k < n; ++k) {
    const float y = toneMapValue(in[k] * scale, T);
    out[k] = lut[std::size_t(y * float(kLutSize - 1) + 0.5f)];
  }
}

void checkFrame(const Frame& f, const std::string& path) {
  if (f.width <= 0 || f.height <= 0 || f.rgb.size() != std::size_t(f.width) * f.height * 3)
    throw std::invalid_argument(path + ": frame has no pixels or a size that does not match");
}

}  // namespace

void toneMapToSrgb8(const Frame& frame, double exposureEv, ToneMap toneMap,
                    std::vector<std::uint8_t>& rgb8) {
  const std::size_t n = std::size_t(std::max(frame.width, 0)) * std::max(frame.height, 0) * 3;
  if (rgb8.size() != n) rgb8.resize(n);
  if (n == 0 || frame.rgb.size() < n) return;
  const float scale = float(std::exp2(exposureEv));
  switch (toneMap) {
    case ToneMap::Clamp: toneMapLoop<ToneMap::Clamp>(frame.rgb.data(), n, scale, rgb8.data()); break;
    case ToneMap::Reinhard:
      toneMapLoop<ToneMap::Reinhard>(frame.rgb.data(), n, scale, rgb8.data());
      break;
    case ToneMap::Filmic: toneMapLoop<ToneMap::Filmic>(frame.rgb.data(), n, scale, rgb8.data()); break;
  }
}

void writeFramePng(const Frame& frame, double exposureEv, ToneMap toneMap,
                   const std::string& path) {
  checkFrame(frame, path);
  std::vector<std::uint8_t> rgb8;
  toneMapToSrgb8(frame, exposureEv, toneMap, rgb8);
  writeImage(path, frame.width, frame.height, 3, rgb8.data(), "png");
}

void writeFrameExr(const Frame& frame, double exposureEv, const std::string& path) {
  checkFrame(frame, path);
  if (exposureEv == 0.0) {
    writeImage(path, frame.width, frame.height, 3, frame.rgb.data(), "openexr");
    return;
  }
  const float scale = float(std::exp2(exposureEv));
  std::vector<float> scaled(frame.rgb.size());
  for (std::size_t k = 0; k < scaled.size(); ++k) scaled[k] = frame.rgb[k] * scale;
  writeImage(path, frame.width, frame.height, 3, scaled.data(), "openexr");
}

}  // namespace occ
