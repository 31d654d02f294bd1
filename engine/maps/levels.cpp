#include "engine/maps/levels.hpp"

#include "engine/maps/convert_detail.hpp"

#include <Imath/half.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace occ {

std::vector<Layout> levelLayouts(const Layout& base) {
  std::vector<Layout> out{base};
  while (out.back().delta() * 2.0 <= kCoarsestLevelDelta)
    out.push_back(Layout::fromDelta(base.kind(), out.back().delta() * 2.0, base.guard()));
  return out;
}

namespace {

// A bilinear tap at continuous pixel coordinates, clamped to the image (double: off the hot
// path): texels (i, j), (i1, j), (i, j1), (i1, j1) and the weights.
struct Tap {
  int i = 0, i1 = 0, j = 0, j1 = 0;
  double fx = 0, fy = 0;
};

Tap tapAt(int w, int h, double px, double py) {
  const double x = std::clamp(px - 0.5, 0.0, double(w - 1));
  const double y = std::clamp(py - 0.5, 0.0, double(h - 1));
  Tap t;
  t.i = std::min(int(x), std::max(w - 2, 0)), t.j = std::min(int(y), std::max(h - 2, 0));
  t.fx = x - t.i, t.fy = y - t.j;
  t.i1 = std::min(t.i + 1, w - 1), t.j1 = std::min(t.j + 1, h - 1);
  return t;
}

void blend(const Tap& t, const float* a, const float* b, const float* c, const float* d,
           double rgb[3]) {
  for (int k = 0; k < 3; ++k)
    rgb[k] = (1 - t.fy) * ((1 - t.fx) * double(a[k]) + t.fx * double(b[k])) +
             t.fy * ((1 - t.fx) * double(c[k]) + t.fx * double(d[k]));
}

// One axis of the box filter: for each texel index of the coarser level along it (the whole
// image: every part along this axis has the same size), the finer texels it averages and their
// weights, or none when a tap would need a texel beyond the finer part's band.
struct Axis {
  struct Taps {
    int first = 0, n = 0;  // finer indices first .. first + n - 1
    float w[4] = {0, 0, 0, 0};
  };
  std::vector<Taps> taps;  // n == 0: outside the finer band
};

// Part p's local coordinate c (guard included, texel centres at +0.5) of a part of nc interior
// texels maps to the finer part's G + (c - G) nf / nc: the same parameter of the part.
Axis axis(int parts, int coarsePart, int finerPart, int guard) {
  Axis a;
  a.taps.resize(std::size_t(parts) * std::size_t(coarsePart));
  const double scale = double(finerPart - 2 * guard) / double(coarsePart - 2 * guard);
  for (int p = 0; p < parts; ++p)
    for (int c = 0; c < coarsePart; ++c) {
      Axis::Taps t;
      int idx[4];
      double w[4];
      bool inside = true;
      for (int q = 0; q < 2; ++q) {
        const double x = guard + (c + 0.25 + 0.5 * q - guard) * scale - 0.5;
        const int i = int(std::floor(x));
        const double f = x - i;
        idx[2 * q] = i, idx[2 * q + 1] = i + 1;
        w[2 * q] = 0.5 * (1 - f), w[2 * q + 1] = 0.5 * f;
        inside = inside && i >= 0 && i + 1 < finerPart;
      }
      if (inside) {
        t.first = std::min(idx[0], idx[2]);
        t.n = std::max(idx[1], idx[3]) - t.first + 1;
        double sum[4] = {0, 0, 0, 0};
        for (int k = 0; k < 4; ++k) sum[idx[k] - t.first] += w[k];
        for (int k = 0; k < t.n; ++k) t.w[k] = float(sum[k]);
        t.first += p * finerPart;
      }
      a.taps[std::size_t(p) * std::size_t(coarsePart) + std::size_t(c)] = t;
    }
  return a;
}

// What the box filter of one level needs, shared by nextLevel and NextLevelStream.
struct Plan {
  Layout fine, coarse;
  detail::Parts pf, pc;
  Axis ax, ay;
  bool clover = false;
  int N = 0;

  explicit Plan(const Layout& fl)
      : fine(fl),
        coarse(Layout::fromDelta(fl.kind(), fl.delta() * 2.0, fl.guard())),
        pf(detail::partsOf(fine)),
        pc(detail::partsOf(coarse)),
        ax(axis(pc.nx, pc.pw, pf.pw, fl.guard())),
        ay(axis(pc.ny, pc.ph, pf.ph, fl.guard())),
        // Clover's squares are two parametrisations, split by their diagonals |b| = |a| (the XZ
        // part where |b| <= |a|, the XY part beyond), which disagree there: texels within 3
        // texels of a diagonal take the exact path too. (Octahedral's warp makes the two agree
        // on the diagonals.)
        clover(fl.kind() == LayoutKind::Clover),
        N(pc.pw - 2 * fl.guard()) {}

  // The outer guard texels, whose taps would leave the finer band, and clover's diagonals.
  bool exact(int i, int j) const {
    if (ay.taps[std::size_t(j)].n == 0 || ax.taps[std::size_t(i)].n == 0) return true;
    if (!clover) return false;
    const double x = (i % pc.pw) + 0.5 - fine.guard(), y = j + 0.5 - fine.guard();
    const double a = x * kPi / N - kHalfPi, b = kHalfPi - y * kPi / N;
    return std::abs(std::abs(b) - std::abs(a)) < 3.0 * kPi / N;
  }

  // Where the exact path of texel (i, j) takes its tap q: the direction of the quarter-texel
  // centre, in the finer level's pixels.
  Vec2d exactTapAt(int i, int j, int q) const {
    return fine.toPixel(coarse.direction(i + 0.25 + 0.5 * (q & 1), j + 0.25 + 0.5 * (q >> 1)));
  }

  // Every texel of coarse row j but the exact ones, into out (the row), from the finer rows it
  // reaches (rows[b] = finer row ay.taps[j].first + b); row: fine width * 3 floats of scratch.
  void fastRow(int j, const float* const* rows, std::vector<float>& row, float* out) const {
    const Axis::Taps& ty = ay.taps[std::size_t(j)];
    if (ty.n == 0) return;
    // The finer rows this row reaches, blended into one; then its texels along x.
    const float* s = rows[0];
    for (std::size_t k = 0; k < row.size(); ++k) row[k] = ty.w[0] * s[k];
    for (int b = 1; b < ty.n; ++b) {
      s = rows[b];
      for (std::size_t k = 0; k < row.size(); ++k) row[k] += ty.w[b] * s[k];
    }
    for (int i = 0; i < coarse.width(); ++i) {
      if (exact(i, j)) continue;
      const Axis::Taps& tx = ax.taps[std::size_t(i)];
      const float* b = row.data() + std::size_t(tx.first) * 3;
      float c[3] = {tx.w[0] * b[0], tx.w[0] * b[1], tx.w[0] * b[2]};
      for (int a = 1; a < tx.n; ++a)
        for (int k = 0; k < 3; ++k) c[k] += tx.w[a] * b[3 * a + k];
      float* o = out + std::size_t(i) * 3;
      o[0] = c[0], o[1] = c[1], o[2] = c[2];
    }
  }
};

}  // namespace

EnvMap nextLevel(const EnvMap& finer) {
  const Plan plan(finer.layout);
  EnvMap lv = allocateEnvMap(plan.coarse, Fill::None);
  lv.meta = finer.meta;
  const int w = lv.width(), h = lv.height(), fw = finer.width(), fh = finer.height();
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 4), [&](const tbb::blocked_range<int>& r) {
    std::vector<float> row(std::size_t(fw) * 3);
    for (int j = r.begin(); j != r.end(); ++j) {
      const Axis::Taps& ty = plan.ay.taps[std::size_t(j)];
      const float* rows[4] = {};
      for (int b = 0; b < ty.n; ++b) rows[b] = finer.texel(0, ty.first + b);
      plan.fastRow(j, rows, row, lv.texel(0, j));
      // The exact texels: the mean of four bilinear taps of the finer level at the directions
      // of the quarter-texel centres.
      for (int i = 0; i < w; ++i) {
        if (!plan.exact(i, j)) continue;
        double sum[3] = {0, 0, 0};
        for (int q = 0; q < 4; ++q) {
          const Vec2d p = plan.exactTapAt(i, j, q);
          const Tap t = tapAt(fw, fh, p.x, p.y);
          double c[3];
          blend(t, finer.texel(t.i, t.j), finer.texel(t.i1, t.j), finer.texel(t.i, t.j1),
                finer.texel(t.i1, t.j1), c);
          for (int k = 0; k < 3; ++k) sum[k] += c[k];
        }
        float* o = lv.texel(i, j);
        for (int k = 0; k < 3; ++k) o[k] = float(0.25 * sum[k]);
      }
    }
  });
  return lv;
}

namespace {
// What a half file stores of v (as roundToHalf in tiled_map.cpp).
Imath::half toHalf(float v) {
  return Imath::half(std::clamp(v, -65504.0f, 65504.0f));
}
}  // namespace

struct NextLevelStream::Impl {
  Impl(const Layout& finer, bool half, CoarseRowsFn out)
      : plan(finer), storeHalf(half), rowsOut(std::move(out)) {
    if (rowsOut) {
      // Nothing held: each call's rows go to rowsOut.
    } else if (storeHalf) {
      halves.resize(std::size_t(plan.coarse.texelCount()) * 3);  // every value written once
    } else {
      level = allocateEnvMap(plan.coarse, Fill::None);
    }
    const int w = plan.coarse.width(), h = plan.coarse.height();
    const int fw = plan.fine.width(), fh = plan.fine.height();
    // The exact texels row by row (from every core: exactTapAt maps in double), then their taps.
    std::vector<std::vector<int>> columns(static_cast<std::size_t>(h));
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 16), [&](const tbb::blocked_range<int>& r) {
      for (int j = r.begin(); j != r.end(); ++j)
        for (int i = 0; i < w; ++i)
          if (plan.exact(i, j)) columns[std::size_t(j)].push_back(i);
    });
    std::size_t count = 0;
    for (const auto& c : columns) count += c.size();
    exact.reserve(count);
    for (int j = 0; j < h; ++j)
      for (const int i : columns[std::size_t(j)]) exact.push_back({i, j});
    columns = {};
    taps.resize(count * 4);
    needs.resize(count * 8);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 256),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t e = r.begin(); e != r.end(); ++e)
                          for (int q = 0; q < 4; ++q) {
                            const Vec2d p = plan.exactTapAt(exact[e][0], exact[e][1], q);
                            const Tap t = tapAt(fw, fh, p.x, p.y);
                            const std::size_t k = e * 4 + std::size_t(q);
                            taps[k] = t;
                            needs[k * 2] = {t.j, std::uint32_t(k * 2)};
                            needs[k * 2 + 1] = {t.j1, std::uint32_t(k * 2 + 1)};
                          }
                      });
    // Any order of equal rows: each need writes its own slot.
    tbb::parallel_sort(needs.begin(), needs.end(),
                       [](const Need& a, const Need& b) { return a.y < b.y; });
    values.resize(exact.size() * 4 * 4 * 3);
  }

  // A finer row an exact tap reads: tap pair / 2's row y (its upper row, texels (i, y) and
  // (i1, y), when pair is even; else its lower one), into values[pair * 6].
  struct Need {
    int y;
    std::uint32_t pair;
  };
  Plan plan;
  bool storeHalf;
  CoarseRowsFn rowsOut;
  EnvMap level;                                                        // the coarser level, or
  std::vector<Imath::half, DefaultInitAllocator<Imath::half>> halves;  // its rows as half
  std::vector<std::array<int, 2>> exact;                               // (i, j) of the exact texels
  std::vector<Tap> taps;                                               // 4 per exact texel
  std::vector<Need> needs;                                             // by row
  std::vector<float> values;       // 4 texels of 3 floats per tap
  std::vector<float> exactValues;  // 3 per exact texel, once finishExact has made them
  bool exactDone = false;
  std::size_t nextNeed = 0;
  std::vector<float> window;  // finer rows windowLo .. (the last band's first row) - 1
  int windowLo = 0, received = 0, nextRow = 0;
};

NextLevelStream::NextLevelStream(const Layout& finer, bool storeHalf)
    : impl_(std::make_unique<Impl>(finer, storeHalf, CoarseRowsFn{})) {}
NextLevelStream::NextLevelStream(const Layout& finer, bool storeHalf, CoarseRowsFn rowsOut)
    : impl_(std::make_unique<Impl>(finer, storeHalf, std::move(rowsOut))) {}
NextLevelStream::~NextLevelStream() = default;

void NextLevelStream::addRows(int firstRow, int rows, const float* rgb) {
  Impl& s = *impl_;
  const Plan& plan = s.plan;
  const std::size_t fw3 = std::size_t(plan.fine.width()) * 3;
  if (firstRow != s.received || rows < 0 || firstRow + rows > plan.fine.height())
    throw std::logic_error("NextLevelStream: rows out of order");
  const int end = firstRow + rows;
  // The texels the exact taps read from these rows.
  std::size_t n = s.nextNeed;
  while (n < s.needs.size() && s.needs[n].y < end) ++n;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(s.nextNeed, n, 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t k = r.begin(); k != r.end(); ++k) {
                        const Impl::Need& e = s.needs[k];
                        const Tap& tap = s.taps[e.pair / 2];
                        const float* row = rgb + std::size_t(e.y - firstRow) * fw3;
                        const float* a = row + std::size_t(tap.i) * 3;
                        const float* b = row + std::size_t(tap.i1) * 3;
                        float* o = s.values.data() + std::size_t(e.pair) * 6;
                        o[0] = a[0], o[1] = a[1], o[2] = a[2];
                        o[3] = b[0], o[4] = b[1], o[5] = b[2];
                      }
                    });
  s.nextNeed = n;
  s.received = end;
  // The coarse rows whose finer rows are all here.
  const int h = plan.coarse.height();
  const std::size_t cw3 = std::size_t(plan.coarse.width()) * 3;
  int last = s.nextRow;
  while (last < h) {
    const Axis::Taps& ty = plan.ay.taps[std::size_t(last)];
    if (ty.n > 0 && ty.first + ty.n > end) break;
    ++last;
  }
  // Rows of this band are read where they are; the window holds the few before it.
  auto finerRow = [&](int y) {
    return y >= firstRow ? rgb + std::size_t(y - firstRow) * fw3
                         : s.window.data() + std::size_t(y - s.windowLo) * fw3;
  };
  // Where coarse row j goes: the level (or its halves), or this call's rows for rowsOut (the
  // exact texels left 0 until finish).
  const std::size_t outRows = s.rowsOut ? std::size_t(last - s.nextRow) : 0;
  std::vector<float> outFloats(s.storeHalf ? 0 : outRows * cw3);
  std::vector<Imath::half> outHalves(s.storeHalf ? outRows * cw3 : 0);
  tbb::parallel_for(
      tbb::blocked_range<int>(s.nextRow, last, 4), [&](const tbb::blocked_range<int>& r) {
        std::vector<float> row(fw3), coarse(s.storeHalf ? cw3 : 0);
        for (int j = r.begin(); j != r.end(); ++j) {
          const Axis::Taps& ty = plan.ay.taps[std::size_t(j)];
          const float* rows[4] = {};
          for (int b = 0; b < ty.n; ++b) rows[b] = finerRow(ty.first + b);
          const std::size_t k0 = std::size_t(j - (s.rowsOut ? s.nextRow : 0)) * cw3;
          if (!s.storeHalf) {
            plan.fastRow(j, rows, row, s.rowsOut ? outFloats.data() + k0 : s.level.texel(0, j));
            continue;
          }
          plan.fastRow(j, rows, row, coarse.data());
          Imath::half* o = (s.rowsOut ? outHalves.data() : s.halves.data()) + k0;
          for (std::size_t k = 0; k < cw3; ++k) o[k] = toHalf(coarse[k]);
        }
      });
  if (s.rowsOut && last > s.nextRow)
    s.rowsOut(s.nextRow, last - s.nextRow,
              s.storeHalf ? static_cast<const void*>(outHalves.data()) : outFloats.data());
  s.nextRow = last;
  // Keep the finer rows from the first the next coarse row reaches (two or three).
  const int keep = last < h ? std::min(end, plan.ay.taps[std::size_t(last)].first) : end;
  std::vector<float> kept(std::size_t(end - keep) * fw3);
  for (int y = keep; y < end; ++y)
    std::copy_n(finerRow(y), fw3, kept.data() + std::size_t(y - keep) * fw3);
  s.window = std::move(kept);
  s.windowLo = keep;
}

EnvMap NextLevelStream::finish(const MapMetadata& meta) {
  Impl& s = *impl_;
  if (s.rowsOut) throw std::logic_error("NextLevelStream: rows handed over; use finishInto");
  if (s.storeHalf) {
    s.level = allocateEnvMap(s.plan.coarse, Fill::None);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.halves.size(), std::size_t(1) << 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k)
                          s.level.rgb[k] = float(s.halves[k]);
                      });
    s.halves = {};
  }
  EnvMap out = std::move(s.level);
  finishInto(out);
  out.meta = meta;
  return out;
}

void NextLevelStream::finishInto(EnvMap& level) {
  const Impl& s = *impl_;
  if (!(level.layout == s.plan.coarse) ||
      level.rgb.size() != std::size_t(s.plan.coarse.texelCount()) * 3)
    throw std::logic_error("NextLevelStream: finishInto a level of another layout");
  if (!s.exactDone) finishExact();
  finishRows(0, level.height(), level.rgb.data());
}

void NextLevelStream::finishExact() {
  Impl& s = *impl_;
  if (s.exactDone) return;
  if (s.received != s.plan.fine.height() || s.nextRow != s.plan.coarse.height())
    throw std::logic_error("NextLevelStream: finished before every row was added");
  s.exactValues.resize(s.exact.size() * 3);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.exact.size(), 1024),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t e = r.begin(); e != r.end(); ++e) {
                        double sum[3] = {0, 0, 0};
                        for (std::size_t q = 0; q < 4; ++q) {
                          const float* v = s.values.data() + (e * 4 + q) * 12;
                          double c[3];
                          blend(s.taps[e * 4 + q], v, v + 3, v + 6, v + 9, c);
                          for (int k = 0; k < 3; ++k) sum[k] += c[k];
                        }
                        float* o = s.exactValues.data() + e * 3;
                        for (int k = 0; k < 3; ++k) {
                          o[k] = float(0.25 * sum[k]);
                          if (s.storeHalf) o[k] = float(toHalf(o[k]));
                        }
                      }
                    });
  // What the taps read is no longer needed.
  s.taps = {}, s.needs = {}, s.values = {}, s.window = {};
  s.exactDone = true;
}

void NextLevelStream::finishRows(int firstRow, int rows, float* rgb) const {
  const Impl& s = *impl_;
  if (!s.exactDone) throw std::logic_error("NextLevelStream: finishRows before finishExact");
  if (firstRow < 0 || rows < 0 || firstRow + rows > s.plan.coarse.height())
    throw std::logic_error("NextLevelStream: finishRows beyond the coarser level");
  // The exact texels are in order of rows, and of columns within a row.
  const auto byRow = [](const std::array<int, 2>& e, int j) { return e[1] < j; };
  const auto b = std::lower_bound(s.exact.begin(), s.exact.end(), firstRow, byRow);
  const auto e = std::lower_bound(b, s.exact.end(), firstRow + rows, byRow);
  const std::size_t w3 = std::size_t(s.plan.coarse.width()) * 3;
  for (auto it = b; it != e; ++it) {
    const float* v = s.exactValues.data() + std::size_t(it - s.exact.begin()) * 3;
    float* o = rgb + std::size_t((*it)[1] - firstRow) * w3 + std::size_t((*it)[0]) * 3;
    o[0] = v[0], o[1] = v[1], o[2] = v[2];
  }
}

std::int64_t NextLevelStream::bytesHeld(const Layout& finer, bool storeHalf, int finerRows) {
  const Plan plan(finer);
  const std::int64_t cw = plan.coarse.width(), ch = plan.coarse.height();
  std::int64_t rows = 0, columns = 0;
  for (const Axis::Taps& t : plan.ay.taps) rows += t.n == 0;
  for (const Axis::Taps& t : plan.ax.taps) columns += t.n == 0;
  // Clover's diagonals: |a| within 3 texels of |b| is two open runs 6 texels long a row in
  // each square (a near |b| and near -|b|): at most 12 texels.
  const std::int64_t exact = rows * cw + columns * ch + (plan.clover ? 12 * ch * plan.pc.nx : 0);
  const std::int64_t perExact =
      std::int64_t(sizeof(std::array<int, 2>) + 4 * sizeof(Tap) + 8 * sizeof(Impl::Need) +
                   16 * 3 * sizeof(float) + 3 * sizeof(float) + sizeof(int));
  const std::int64_t fw3 = std::int64_t(finer.width()) * 3, cw3 = cw * 3;
  const std::int64_t threads = tbb::this_task_arena::max_concurrency();
  // The kept finer rows (at most 4) and their copy; a call's coarser rows (half its finer
  // rows, and the two the window completes); each task's blended row and coarser row.
  const std::int64_t window = 2 * 4 * fw3 * std::int64_t(sizeof(float));
  const std::int64_t out =
      (std::int64_t(finerRows) / 2 + 2) * cw3 * std::int64_t(storeHalf ? 2 : 4);
  const std::int64_t tasks = threads * (fw3 + cw3) * std::int64_t(sizeof(float));
  return exact * perExact + ch * std::int64_t(sizeof(std::vector<int>)) + window + out + tasks;
}

}  // namespace occ
