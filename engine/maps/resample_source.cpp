#include "engine/maps/resample_source.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace occ::detail {

RipLevels latlongRipLevels(const EnvMap& src, float* scratch, std::size_t scratchFloats) {
  RipLevels rip;
  const int h = src.height();
  SourceLevel base;
  base.top = base.bottom = src.rgb.data();
  base.w = src.width(), base.h = h, base.cap = h;
  base.stride = std::size_t(base.w) * 3;
  base.wrap = true;
  rip.levels.push_back(base);
  // Plan the levels (their sizes and caps), then place and fill them.
  std::vector<std::size_t> offset;
  std::size_t total = 0;
  for (int l = 1; rip.levels.back().w % 2 == 0 && rip.levels.back().w / 2 >= 32; ++l) {
    const SourceLevel& below = rip.levels.back();
    const double c = std::min(1.0, 1.5 / double(1 << std::min(l, 30)));
    // Rows whose centre latitude has cos <= c: |latitude| >= acos(c), from each pole.
    int cap = int(std::ceil(double(h) * (0.5 - std::acos(c) / kPi))) + 2;
    if (2 * cap >= h) cap = h;
    cap = std::min(cap, below.cap);
    if (cap <= 0) break;
    SourceLevel lv = below;
    lv.w = below.w / 2;
    lv.cap = cap;
    lv.stride = std::size_t(lv.w) * 3;
    lv.xScale = below.xScale * 0.5;
    offset.push_back(total);
    total += std::size_t(lv.full() ? h : 2 * cap) * lv.stride;
    rip.levels.push_back(lv);
  }
  float* store = scratch;
  if (total > scratchFloats || !scratch) {
    resizeZeroed(rip.own, total, Fill::None);  // every texel written below
    store = rip.own.data();
  }
  for (std::size_t l = 1; l < rip.levels.size(); ++l) {
    SourceLevel& lv = rip.levels[l];
    const SourceLevel& below = rip.levels[l - 1];
    const int rows = lv.full() ? h : 2 * lv.cap, cap = lv.cap;
    lv.top = store + offset[l - 1];
    lv.bottom = lv.full() ? lv.top : lv.top + std::size_t(cap) * lv.stride;
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 16), [&](const tbb::blocked_range<int>& r) {
      for (int k = r.begin(); k != r.end(); ++k) {
        const int j = lv.full() || k < cap ? k : h - cap + (k - cap);  // the row this is
        const float* b = below.row(j);
        float* o = const_cast<float*>(lv.row(j));
        for (int i = 0; i < lv.w; ++i)
          for (int ch = 0; ch < 3; ++ch) o[i * 3 + ch] = 0.5f * (b[6 * i + ch] + b[6 * i + 3 + ch]);
      }
    });
  }
  return rip;
}

void blendRows(const SourceLevel& s, const Filter1D& fy, int jj, float* row) {
  const Filter1D::Taps& t = fy.taps[std::size_t(jj)];
  const std::size_t n = std::size_t(s.w) * 3;
  for (int b = 0; b < t.n; ++b) {
    int j = t.first + b;
    std::size_t shift = 0;
    if (s.wrap && (j < 0 || j >= s.h)) {
      j = j < 0 ? -1 - j : 2 * s.h - 1 - j;
      shift = std::size_t(s.w / 2) * 3;
    }
    const float* src = s.row(std::clamp(j, 0, s.h - 1));
    const float w = fy.weights[t.offset + std::size_t(b)];
    // row[k] (+)= w * src[(k + shift) mod n], in the two runs the shift makes.
    auto apply = [&](float* o, const float* in, std::size_t len) {
      if (b == 0)
        for (std::size_t k = 0; k < len; ++k) o[k] = w * in[k];
      else
        for (std::size_t k = 0; k < len; ++k) o[k] += w * in[k];
    };
    apply(row, src + shift, n - shift);
    apply(row + (n - shift), src, shift);
  }
}

float sourceMean(const EnvMap& src) {
  double sum = 0;
  std::int64_t n = 0;
  for (int j = 0; j < src.height(); j += 16)
    for (int i = 0; i < src.width(); i += 16, ++n) {
      const float* t = src.texel(i, j);
      sum += double(t[0]) + double(t[1]) + double(t[2]);
    }
  return float(std::max(1e-6, sum / (3.0 * double(std::max<std::int64_t>(n, 1)))));
}

}  // namespace occ::detail
