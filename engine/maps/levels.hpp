// The mip levels of a map, shared by the ray caster's in-memory maps and the tiled map files so
// that both hold the same texels: level 0 is the map with guard kRenderGuard; level k + 1 is the
// same layout at twice level k's delta (its own full guard band, so taps near a part's edge never
// mix parts at any level). Each texel of level k + 1 is the mean of four bilinear taps of level k
// at its four quarter-texel centres carried to level k through the part's own parametrisation
// (the same part, the same local coordinates: every layout's pixel coordinates are affine in its
// parts' parameters), a 2 x 2 box filter that is separable and costs a few multiply-adds a
// texel. The guard band and the redundant region hold their direction's radiance in both
// levels, so this is the radiance of the quarter-texel directions wherever the part's
// parametrisation owns them. The outer guard texels, whose taps would need texels beyond level
// k's band (two a side), take the four taps at their quarter-texel directions through
// Layout::toPixel instead. Levels stop once a level's texels are coarser than
// kCoarsestLevelDelta.
#pragma once

#include "engine/maps/env_map.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace occ {

// A level whose delta is above this is not made (a part is then about 30 texels wide): no view
// of a few pixels needs less.
inline constexpr double kCoarsestLevelDelta = 0.2;

// The layouts of every level of a map whose finest level is `base` (base first; every level
// with base's kind and guard).
std::vector<Layout> levelLayouts(const Layout& base);

// The next coarser level of `finer` (any layout, guard >= 1): layout
// Layout::fromDelta(kind, 2 * delta, finer.layout.guard()). Parallel and deterministic (the same
// texels whatever the thread count); meta is copied.
EnvMap nextLevel(const EnvMap& finer);

// nextLevel of a finer level that arrives in bands of rows (a writer streaming level 0), bit for
// bit the same texels. It holds the coarser level whole (a quarter of the finer one), the two or
// three finer rows the next coarse row still needs, and, for the texels whose taps go through
// the mapping (the outer guard ring, clover's diagonals), the finer texels those taps read,
// picked out of the bands as they pass.
//
// storeHalf: the coarser rows are held rounded to half as half (half the memory: a 32768-wide
// map's level 1 is 2 GiB as float), for a writer that stores them so anyway; finish() then
// returns the texels rounded so (clamped to +-65504, as a half file stores them).
class NextLevelStream {
 public:
  // Coarser rows firstRow .. firstRow + rows - 1 as they are made (coarse width * 3 values a
  // row: Imath::half when storeHalf, else float), in order, every row once; the exact texels'
  // values in them are undefined until finishInto.
  using CoarseRowsFn = std::function<void(int firstRow, int rows, const void* texels)>;

  explicit NextLevelStream(const Layout& finer, bool storeHalf = false);
  // The coarser rows are not held but handed to rowsOut (the exact texels' taps still are).
  NextLevelStream(const Layout& finer, bool storeHalf, CoarseRowsFn rowsOut);
  ~NextLevelStream();
  NextLevelStream(const NextLevelStream&) = delete;
  NextLevelStream& operator=(const NextLevelStream&) = delete;

  // Finer rows firstRow .. firstRow + rows - 1 (width * 3 floats a row), every row once, in
  // order from row 0. Computes the coarser rows they complete, in parallel.
  void addRows(int firstRow, int rows, const float* rgb);

  // The coarser level (meta as given), once every finer row has been added (not with rowsOut).
  EnvMap finish(const MapMetadata& meta);
  // The exact texels written into `level` (the coarser layout, holding the rows rowsOut was
  // given, as float), once every finer row has been added: then it is finish's level.
  void finishInto(EnvMap& level);
  // The same in bands, for a writer that reads the coarser level back band by band: the exact
  // texels' values are computed once (the finer texels their taps read are then released);
  // finishRows writes those of coarser rows firstRow .. firstRow + rows - 1 into rgb (the
  // coarser width * 3 floats a row, holding those rows as rowsOut gave them), any rows in any
  // order.
  void finishExact();
  void finishRows(int firstRow, int rows, float* rgb) const;

  // What a stream with rowsOut holds at most, in bytes, when its finer rows arrive in calls of
  // at most finerRows rows: the finer texels the exact taps read, the taps and the exact texels'
  // values, the finer rows kept between calls and the coarser rows of one call (as stored).
  static std::int64_t bytesHeld(const Layout& finer, bool storeHalf, int finerRows);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace occ
