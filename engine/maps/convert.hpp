// Getting maps in and out of every layout: image input (any equirectangular image engine/io
// reads, or an OCC map: input.cpp), antialiased energy-preserving resampling between layouts
// (resample.cpp, resample_source.*), guard-band filling (guard.cpp), the half/float choice and
// the NaN/Inf/negative policy (policy.cpp) and the statistics `occ info` prints (map_stats.cpp).
// docs/map-format.md documents the policies.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/maps/map_file.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace occ {

// ---- Input ----------------------------------------------------------------------------------

struct PanoramaOptions {
  // A partial equirectangular panorama covering hfov x vfov degrees, centred on forward. When
  // only one is given the other follows from the image's aspect (square texels). Without
  // either, the image must be exactly 2:1.
  std::optional<double> hfovDeg, vfovDeg;
  // Where a partial panorama's centre lies (GPano's cropped area, a tour's v_offset): degrees
  // right of forward and above the horizon. The covered region is a latlong box around it.
  double centreYawDeg = 0.0, centrePitchDeg = 0.0;
  std::int64_t maxBytes = kDefaultMaxMapBytes;
};

// Reads `path`: an OCC map file (any layout; returned as stored) or any image OpenImageIO reads
// (EXR, HDR, TIFF, PNG, JPEG, ...) taken as an equirectangular panorama: a latlong map with guard
// 0 and width W. 8-bit (and other integer) inputs are linearised from sRGB; float inputs are
// taken as linear. Greyscale becomes grey RGB, alpha is dropped. A partial panorama is placed
// centred on (centreYawDeg, centrePitchDeg), the rest black, and meta.covered says where it is
// (a box that reaches beyond a pole is cut there). meta.source is set to the file name.
// Throws MapError (message starts with path) for unreadable, truncated or zero-size images,
// a wrong aspect, or an image larger than options.maxBytes.
// Reports the fraction read from the calling thread.
EnvMap loadPanoramaOrMap(const std::string& path, const PanoramaOptions& options = {},
                         const ProgressFn& progress = {});

// ---- Resampling -----------------------------------------------------------------------------

// Same layout and delta, another guard band. Interior texels are copied; guard texels hold the
// radiance of the direction the parametrisation extends to, copied exactly where that direction
// is a texel centre of the map (latlong column wrap and pole crossing for even W, cross column
// wrap) and bilinearly interpolated otherwise.
EnvMap withGuard(const EnvMap& map, int guard);

// The delta maps are made at: the source's (2 pi / W for an equirect image) over sqrt 2, twice
// the texels the source's own resolution needs. The resampled map is then interpolated again by
// the view: with the default filter, a view of a map at the source's delta is up to 1.7 dB below
// one reprojected straight from the source against nona, at this delta up to 0.60 dB
// (docs/measurements.md, "Resampling filters").
double defaultDelta(const EnvMap& src);

// Where convert's time went, in seconds: the output image (allocate: fresh pages, faulted in
// from all cores), the source's coarser copies (prepare: a latlong source's polar levels, kept in
// the output's separable rows where it has them, which are filled last) and the resampling.
struct ConvertTiming {
  double prepare = 0, allocate = 0, resample = 0;
  double total() const { return prepare + allocate + resample; }
};

// The taps the resampler averages over each texel's footprint. Box: bilinear taps, a box filter
// over the footprint of the bilinearly reconstructed source (blurs twice where the texels are no
// larger than the source's). CatmullRom: Catmull-Rom taps clamped to the range of the 2 x 2
// source texels around each (no ringing), over a box shrunk by the cubic's width: one tap at the
// texel's centre where the texel is no larger than the source's (it reconstructs), the whole
// footprint where it is much larger (it integrates), continuously between; where the taps' range
// is large beside the source's mean (a sun) it fades to the box filter, which keeps the energy.
// docs/measurements.md ("Resampling filters") compares them.
enum class ResampleFilter : std::uint8_t { Box, CatmullRom };
inline constexpr ResampleFilter kAllResampleFilters[] = {ResampleFilter::Box,
                                                         ResampleFilter::CatmullRom};
inline constexpr ResampleFilter kDefaultResampleFilter = ResampleFilter::CatmullRom;
const char* resampleFilterName(ResampleFilter f);  // "box", "catmull-rom"
std::optional<ResampleFilter> parseResampleFilter(const std::string& name);

// Resamples src into the layout dst: every texel of dst (guard band and the redundant region
// included) integrates the source over the texel's footprint: a grid of samples spaced at most
// one source texel apart, at least 2 x 2, each a bilinear tap of the source (near the poles of a
// latlong source, on a copy box-filtered along x). Energy
// preserving: the solid-angle-weighted mean radiance agrees within 0.5 % for band-limited
// content. Parallel (oneTBB); progress is reported from the calling thread. meta is copied from
// src. A latlong source is read in place, any other source with a guard band below 2 is copied
// with one first.
//
// sourceRotation takes a direction of the result to the source's direction of it (a photograph's
// horizon correction, horizonRotation): the source is looked up rotated, in the same single
// resampling. The identity (the default) changes nothing, to the last bit.
EnvMap convert(const EnvMap& src, const Layout& dst, const ProgressFn& progress = {},
               ConvertTiming* timing = nullptr, ResampleFilter filter = kDefaultResampleFilter,
               const Mat3d& sourceRotation = Mat3d(1.0));

// convert() band by band, for a writer that never holds the output whole (writeMapInBands,
// engine/maps/tiled_map_writer.hpp): operator() fills rows firstRow .. firstRow + rows - 1 of the
// map convert(src, dst, filter) returns, bit for bit, asked for in order from row 0 (the bands'
// heights are free). Holds only the source's coarser copies (a latlong source's polar levels,
// made when the first band needs them) and the few guard texels a band copies from another
// (copyCoincidentGuardTexels). src must outlive it. Parallel within each band. sourceRotation
// as convert's.
class ConvertBands {
 public:
  ConvertBands(const EnvMap& src, const Layout& dst, ResampleFilter filter = kDefaultResampleFilter,
               const Mat3d& sourceRotation = Mat3d(1.0));
  ~ConvertBands();
  ConvertBands(const ConvertBands&) = delete;
  ConvertBands& operator=(const ConvertBands&) = delete;
  void operator()(int firstRow, int rows, float* rgb);
  // The time spent so far: prepare (the source's copies), resample (the bands).
  ConvertTiming timing() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- Policies -------------------------------------------------------------------------------

struct TexelCounts {
  std::int64_t nan = 0;       // texels with at least one NaN channel
  std::int64_t inf = 0;       // texels with at least one infinite channel
  std::int64_t negative = 0;  // texels with at least one negative (finite) channel
  bool any() const { return nan || inf || negative; }
};

enum class NegativePolicy : std::uint8_t { Keep, Clamp };

// Counts NaN, Inf and negative texels without changing anything.
TexelCounts countTexels(const EnvMap& map);

// The documented policy (docs/map-format.md): NaN -> 0; +Inf -> the largest finite value of
// that channel in the map (0 if none); -Inf -> 0; negatives kept (Keep: real panoramas carry
// small negative noise, and keeping it keeps the mean) or set to 0 (Clamp). Returns the counts
// found before the change.
TexelCounts sanitizeTexels(EnvMap& map, NegativePolicy negatives = NegativePolicy::Keep);

struct PixelTypeChoice {
  PixelType type = PixelType::Half;
  std::string reason;  // one line, e.g. "float: max value 1.3e+05 exceeds half's 65504"
};

// Half when every finite value fits half's range (|v| <= 65504) and precision (at most 0.1 % of
// the non-zero values below half's smallest normal, 6.1e-5, where it keeps fewer than 11 bits);
// float otherwise.
PixelTypeChoice chooseMapPixelType(const EnvMap& map);

// ---- Statistics -----------------------------------------------------------------------------

struct MapStats {
  std::int64_t texels = 0, usedTexels = 0;
  double usedFraction = 0;
  double solidAngle = 0;  // total over the used texels (about 4 pi)
  // Rec. 709 luminance over the used texels, NaN and Inf texels skipped; the mean weighted by
  // each texel's solid angle (exact integral where the layout has one).
  double minLuminance = 0, maxLuminance = 0, meanLuminance = 0;
  Vec3d meanRgb{0.0};  // solid-angle-weighted, per channel
  TexelCounts counts;  // over every stored texel
};

MapStats mapStats(const EnvMap& map);

// Rec. 709 / sRGB-primaries luminance.
inline double luminance(double r, double g, double b) {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

}  // namespace occ
