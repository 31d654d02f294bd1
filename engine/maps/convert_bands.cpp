// The conversion's driver (convert.hpp: convert, ConvertBands): the source prepared for the
// resampler (a guard band for a source without one, a latlong source's polar levels), the rows
// resampled (resample.cpp: RowResampler), then the guard texels that repeat others copied.
#include "engine/maps/convert.hpp"
#include "engine/maps/convert_detail.hpp"
#include "engine/maps/resample_source.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <vector>

namespace occ {

namespace {

using namespace detail;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The same texels (only the guard band differs, or nothing): copied instead of resampled.
bool sameTexels(const Layout& src, const Layout& dst) {
  return src.kind() == dst.kind() &&
         src.width() - 2 * src.guard() * partsOf(src).nx ==
             dst.width() - 2 * dst.guard() * partsOf(dst).nx &&
         src.height() - 2 * src.guard() * partsOf(src).ny ==
             dst.height() - 2 * dst.guard() * partsOf(dst).ny;
}

// The source as the resampler reads it. A latlong source is read in place (its taps wrap); any
// other needs a guard band of 2 texels beyond every position toPixel returns.
struct Prepared {
  EnvMap copy;
  const EnvMap* s = nullptr;
  RipLevels rip;  // level 0, the source, until makeLevels
  bool latlong = false;
  float mean = 1.0f;

  Prepared(const EnvMap& src, ResampleFilter filter)
      : latlong(src.layout.kind() == LayoutKind::LatLong) {
    if ((latlong && src.layout.guard() != 0) || (!latlong && src.layout.guard() < 2))
      copy = withGuard(src, latlong ? 0 : kRenderGuard);
    s = copy.rgb.empty() ? &src : &copy;
    SourceLevel lv;
    lv.top = lv.bottom = s->rgb.data();
    lv.w = s->width(), lv.h = lv.cap = s->height();
    lv.stride = std::size_t(lv.w) * 3;
    lv.wrap = latlong;  // what latlongRipLevels makes its level 0
    rip.levels.push_back(lv);
    mean = filter == ResampleFilter::Box ? 1.0f : sourceMean(*s);
  }
  bool levelsMade() const { return !latlong || rip.levels.size() > 1; }
  // A latlong source's polar levels, in scratch when it is large enough. Level 0 stays as it
  // is, so a resampler made before keeps working.
  void makeLevels(float* scratch, std::size_t floats) {
    if (!levelsMade()) rip = latlongRipLevels(*s, scratch, floats);
  }
};

}  // namespace

EnvMap convert(const EnvMap& src, const Layout& dst, const ProgressFn& progress,
               ConvertTiming* timing, ResampleFilter filter, const Mat3d& sourceRotation) {
  auto t = Clock::now();
  auto lap = [&](double ConvertTiming::*field) {
    if (timing) timing->*field = since(t);
    t = Clock::now();
  };
  if (timing) *timing = {};
  checkImage(src, "convert");
  if (sourceRotation == Mat3d(1.0) && sameTexels(src.layout, dst)) {
    EnvMap out = withGuard(src, dst.guard());
    out.layout = dst;
    lap(&ConvertTiming::resample);
    if (progress) progress(1.0);
    return out;
  }
  // Zeroed (from all cores) although the resampler writes every texel: the fresh pages' faults
  // are then timed apart, and a texel of the tiles missed by a bug would be black, not garbage.
  EnvMap out = allocateEnvMap(dst);
  out.meta = src.meta;
  lap(&ConvertTiming::allocate);
  Prepared p(src, filter);
  const auto r = makeRowResampler(p.s->layout, dst, p.rip.levels, filter, p.mean, sourceRotation);
  // The levels borrow the output's separable rows, which the resampler fills last.
  const auto [s0, s1] = r->separableBlock();
  const std::size_t rowFloats = std::size_t(dst.width()) * 3;
  p.makeLevels(out.rgb.data() + std::size_t(s0) * rowFloats, std::size_t(s1 - s0) * rowFloats);
  lap(&ConvertTiming::prepare);
  ProgressCounter counter(progress, dst.texelCount());
  r->fill(0, dst.height(), out.rgb.data(), counter);
  copyCoincidentGuardTexels(out);
  lap(&ConvertTiming::resample);
  counter.finish();
  return out;
}

struct ConvertBands::Impl {
  Layout dst;
  EnvMap same;  // the whole output when only the guard band changes
  std::optional<Prepared> prep;
  std::unique_ptr<RowResampler> rows;
  std::pair<int, int> separable{0, 0};
  // copyCoincidentGuardTexels across bands: the copies (by destination row), their order by
  // source row, and each source texel's value once its band has been resampled.
  std::vector<GuardCopy> copies;
  std::vector<std::size_t> bySource;
  std::vector<float> sourceValue;
  std::size_t nextSource = 0, nextCopy = 0;
  int received = 0;
  ConvertTiming timing;

  // The polar levels once a window needs them (not for a separable block alone: cross's upper
  // block from a latlong source is read from level 0, and comes first).
  void levelsFor(int y0, int y1) {
    if (!prep || prep->levelsMade() || (y0 >= separable.first && y1 <= separable.second)) return;
    const auto t = Clock::now();
    prep->makeLevels(nullptr, 0);
    timing.prepare += since(t);
  }
  void resample(int y0, int y1, float* out) {
    levelsFor(y0, y1);
    const ProgressFn none;
    ProgressCounter counter(none, 1);
    rows->fill(y0, y1, out, counter);
  }
};

ConvertBands::ConvertBands(const EnvMap& src, const Layout& dst, ResampleFilter filter,
                           const Mat3d& sourceRotation)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const auto t = Clock::now();
  checkImage(src, "convert");
  m.dst = dst;
  if (sourceRotation == Mat3d(1.0) && sameTexels(src.layout, dst)) {
    m.same = withGuard(src, dst.guard());
    m.same.layout = dst;
  } else {
    m.prep.emplace(src, filter);
    m.rows = makeRowResampler(m.prep->s->layout, m.dst, m.prep->rip.levels, filter, m.prep->mean,
                              sourceRotation);
    m.separable = m.rows->separableBlock();
    m.copies = coincidentGuardCopies(dst);
    m.bySource.resize(m.copies.size());
    std::iota(m.bySource.begin(), m.bySource.end(), std::size_t(0));
    std::stable_sort(m.bySource.begin(), m.bySource.end(),
                     [&](std::size_t a, std::size_t b) { return m.copies[a].sj < m.copies[b].sj; });
    m.sourceValue.resize(m.copies.size() * 3);
  }
  m.timing.prepare = since(t);
}

ConvertBands::~ConvertBands() = default;

ConvertTiming ConvertBands::timing() const {
  return impl_->timing;
}

void ConvertBands::operator()(int firstRow, int rows, float* rgb) {
  Impl& m = *impl_;
  const int w = m.dst.width(), end = firstRow + rows;
  if (firstRow != m.received || rows < 0 || end > m.dst.height())
    throw std::logic_error("ConvertBands: rows out of order");
  const std::size_t rowFloats = std::size_t(w) * 3;
  const auto t = Clock::now();
  if (!m.prep) {
    std::memcpy(rgb, m.same.texel(0, firstRow), std::size_t(rows) * rowFloats * sizeof(float));
  } else {
    m.resample(firstRow, end, rgb);
    auto texel = [&](int i, int j) {
      return rgb + std::size_t(j - firstRow) * rowFloats + std::size_t(i) * 3;
    };
    // The values later bands' guard texels copy (sources are never guard texels, so these are
    // final), then this band's copies: from this band or an earlier one, or from a row still
    // to come, resampled now on its own (the same values: rows do not depend on the window).
    for (; m.nextSource < m.bySource.size(); ++m.nextSource) {
      const std::size_t k = m.bySource[m.nextSource];
      const GuardCopy& c = m.copies[k];
      if (c.sj >= end) break;
      std::memcpy(m.sourceValue.data() + 3 * k, texel(c.si, c.sj), 3 * sizeof(float));
    }
    copyWrappedGuardColumns(m.dst, rgb, rows);
    std::map<int, std::vector<float>> later;
    for (; m.nextCopy < m.copies.size() && m.copies[m.nextCopy].j < end; ++m.nextCopy) {
      const GuardCopy& c = m.copies[m.nextCopy];
      const float* v = m.sourceValue.data() + 3 * m.nextCopy;
      if (c.sj >= end) {
        auto [it, fresh] = later.try_emplace(c.sj);
        if (fresh) {
          it->second.resize(rowFloats);
          m.resample(c.sj, c.sj + 1, it->second.data());
        }
        v = it->second.data() + std::size_t(c.si) * 3;
      }
      std::memcpy(texel(c.i, c.j), v, 3 * sizeof(float));
    }
  }
  m.received = end;
  m.timing.resample += since(t);
}

}  // namespace occ
