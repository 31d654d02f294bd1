#include "engine/render/tonemap.hpp"

#include "engine/io/image.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <immintrin.h>

namespace occ {

std::string_view toneMapName(ToneMap t) {
  switch (t) {
    case ToneMap::Clamp:
      return "clamp";
    case ToneMap::Reinhard:
      return "reinhard";
    case ToneMap::Filmic:
      return "filmic";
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

// The steepest part of the curve (slope 12.92 near 0) moves at most 12.92 * 255 / 65535 = 0.05 of
// an 8-bit step between neighbouring entries, so the table is exact to the nearest 8-bit value
// but for rare ties.
const std::array<std::uint8_t, kSrgb8TableSize>& srgb8Table() {
  static const auto lut = [] {
    std::array<std::uint8_t, kSrgb8TableSize> t{};
    for (int i = 0; i < kSrgb8TableSize; ++i)
      t[i] = std::uint8_t(std::lround(255.0 * srgbEncode(double(i) / (kSrgb8TableSize - 1))));
    return t;
  }();
  return lut;
}

namespace {

constexpr int kLutSize = kSrgb8TableSize;

// The tone curve of toneMapValue without its branches, four values at a time (SSE, the x86-64
// baseline): NaN and negatives give 0 (maxps returns its second operand, 0, for a NaN); clamp
// bounds x at 1; Reinhard bounds x at FLT_MAX (where x / (1 + x) rounds to 1, as for Inf);
// filmic bounds x at 1e6 (every x above 7.25 gives more than 1 before the clamp). The same value
// as toneMapValue for every float (tests/render/tonemap_test.cpp checks it on a million bit
// patterns spread over all floats), then the table index as toneMapLoop computed it.
template <ToneMap T>
inline __m128i toneIndex4(const float* in, __m128 scale) {
  const __m128 one = _mm_set1_ps(1.0f);
  __m128 x = _mm_max_ps(_mm_mul_ps(_mm_loadu_ps(in), scale), _mm_setzero_ps());
  __m128 y;
  if constexpr (T == ToneMap::Clamp) {
    y = _mm_min_ps(x, one);
  } else if constexpr (T == ToneMap::Reinhard) {
    x = _mm_min_ps(x, _mm_set1_ps(std::numeric_limits<float>::max()));
    y = _mm_div_ps(x, _mm_add_ps(one, x));
  } else {
    x = _mm_min_ps(x, _mm_set1_ps(1e6f));
    const __m128 num =
        _mm_mul_ps(x, _mm_add_ps(_mm_mul_ps(_mm_set1_ps(2.51f), x), _mm_set1_ps(0.03f)));
    const __m128 den =
        _mm_add_ps(_mm_mul_ps(x, _mm_add_ps(_mm_mul_ps(_mm_set1_ps(2.43f), x), _mm_set1_ps(0.59f))),
                   _mm_set1_ps(0.14f));
    y = _mm_min_ps(_mm_div_ps(num, den), one);
  }
  return _mm_cvttps_epi32(
      _mm_add_ps(_mm_mul_ps(y, _mm_set1_ps(float(kLutSize - 1))), _mm_set1_ps(0.5f)));
}

// Blocks of kBlock values: the curve and the table index four at a time, then the look-ups.
// Large frames over parallel ranges of blocks (a 1280 x 800 frame is 3 million values).
constexpr std::size_t kBlock = 256;
template <ToneMap T>
void toneMapLoop(const float* in, std::size_t n, float scale, std::uint8_t* out) {
  const auto& lut = srgb8Table();
  const __m128 vscale = _mm_set1_ps(scale);
  auto range = [&](std::size_t from, std::size_t to) {
    alignas(16) std::int32_t idx[kBlock];
    for (std::size_t b = from; b < to; b += kBlock) {
      const std::size_t m = std::min(kBlock, to - b);
      std::size_t k = 0;
      for (; k + 4 <= m; k += 4)
        _mm_store_si128(reinterpret_cast<__m128i*>(idx + k), toneIndex4<T>(in + b + k, vscale));
      for (; k < m; ++k)
        idx[k] = std::int32_t(toneMapValue(in[b + k] * scale, T) * float(kLutSize - 1) + 0.5f);
      for (k = 0; k < m; ++k) out[b + k] = lut[std::size_t(idx[k])];
    }
  };
  constexpr std::size_t kGrain = kBlock * 256;
  if (n <= kGrain) {
    range(0, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, (n + kGrain - 1) / kGrain, 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      range(r.begin() * kGrain, std::min(n, r.end() * kGrain));
                    });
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
    case ToneMap::Clamp:
      toneMapLoop<ToneMap::Clamp>(frame.rgb.data(), n, scale, rgb8.data());
      break;
    case ToneMap::Reinhard:
      toneMapLoop<ToneMap::Reinhard>(frame.rgb.data(), n, scale, rgb8.data());
      break;
    case ToneMap::Filmic:
      toneMapLoop<ToneMap::Filmic>(frame.rgb.data(), n, scale, rgb8.data());
      break;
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
