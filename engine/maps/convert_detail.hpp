// The parts of the conversion code (engine/maps/convert.hpp) shared between its files: the
// image check, progress counting from the calling thread, and the parts every layout packs.
// Internal to the maps module.
#pragma once

#include "engine/maps/convert.hpp"
#include "engine/maps/env_map.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

namespace occ::detail {

// Throws std::invalid_argument "WHAT: map image does not match its layout" for a map whose image
// is empty or not its layout's size.
void checkImage(const EnvMap& m, const char* what);

// Calls progress(fraction) from the thread that started the parallel work only: the contract of
// ProgressFn (engine/io/progress.hpp).
class ProgressCounter {
 public:
  ProgressCounter(const ProgressFn& fn, std::int64_t total)
      : fn_(fn), total_(std::max<std::int64_t>(1, total)), caller_(std::this_thread::get_id()) {}
  void add(std::int64_t n) {
    const std::int64_t done = done_ += n;
    if (fn_ && std::this_thread::get_id() == caller_) fn_(double(done) / double(total_));
  }
  void finish() {
    if (fn_) fn_(1.0);
  }

 private:
  const ProgressFn& fn_;
  std::int64_t total_;
  std::atomic<std::int64_t> done_{0};
  std::thread::id caller_;
};

// ---- Parts of a packed image ------------------------------------------------------------------
// Every layout packs congruent parts on a grid (layout.hpp): cross two blocks stacked, clover and
// octahedral two squares side by side, cube six faces in a row, latlong one. Each part has the
// guard band around it, so changing the guard shifts each part by its own offset.
struct Parts {
  int nx = 1, ny = 1;  // parts across and down
  int pw = 0, ph = 0;  // part size, guard included
};

Parts partsOf(const Layout& l);

// Guard texels whose direction is exactly a texel centre of the used part of the same map
// (cylinder and latlong column wrap, latlong's pole crossing for even W) become exact copies of
// that texel, so that the band agrees with the texels it repeats to the last bit: first the
// wrapped columns of cross and cross-ea (copyWrappedGuardColumns, within each row), then every
// coincidentGuardCopies, whose sources are never guard texels (so the order of the copies does
// not matter, and a source holds the value the resampler gave it).
void copyCoincidentGuardTexels(EnvMap& m);
void copyWrappedGuardColumns(const Layout& l, float* rgb, int rows);  // rgb: rows of l's width
struct GuardCopy {
  int i, j, si, sj;  // texel (i, j) <- texel (si, sj)
};
std::vector<GuardCopy> coincidentGuardCopies(const Layout& l);  // by row j

// ---- The resampler, prepared once, filling any window of rows ---------------------------------
struct SourceLevel;
class RowResampler {
 public:
  virtual ~RowResampler() = default;
  // The destination rows whose mapping is separable (filled from level 0 alone; none for
  // filters without the fast paths).
  virtual std::pair<int, int> separableBlock() const = 0;
  // Rows [y0, y1) into out (row y0 first, the whole width, guard texels as resampled: before
  // copyCoincidentGuardTexels), bit for bit the same rows whatever the window.
  virtual void fill(int y0, int y1, float* out, ProgressCounter& progress) = 0;
};
// Which paths fill the texels: All (the fast paths where they apply, the general one
// elsewhere); for tests that compare them, General alone (no fast path, no separable block) or
// Fast alone (texels no fast path fills are left as they were).
enum class ResamplePaths { All, General, Fast };
// src and dst (whose mappings the resampler keeps references to) and levels (a reference: its
// contents may be replaced before a fill, with level 0 unchanged) must outlive it.
std::unique_ptr<RowResampler> makeRowResampler(const Layout& src, const Layout& dst,
                                               const std::vector<SourceLevel>& levels,
                                               ResampleFilter filter, float mean,
                                               const Mat3d& rotation,
                                               ResamplePaths paths = ResamplePaths::All);

}  // namespace occ::detail
