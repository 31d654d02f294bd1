// Measuring frames against the truth, for `occ bench`, the accuracy tests and the viewer's
// --bench alike: ground-truth frames from an exact radiance function (a synthetic scene's
// occ::radiance, engine/scene/scene.hpp, passed in so that the renderer needs no scene), the two
// errors every measurement reports (relative RMSE of the linear frame, PSNR of the picture as
// shown), the median of timings, and the plain latlong ray caster the paper's Table 2 and the
// speed targets compare the OCC caster with.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/render/camera.hpp"
#include "engine/render/raycaster.hpp"

#include <glm/glm.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace occ {

// Exact radiance (linear RGB) arriving from a direction (any non-zero vector); called from
// several threads at once.
using RadianceFn = std::function<glm::vec3(const Vec3d& dir)>;

// A view's ground truth: the linear frame, and the same tone-mapped to 8-bit sRGB with the
// default tone map (what PSNR compares).
struct GroundTruth {
  Frame frame;
  std::vector<std::uint8_t> shown;
};

// The exact picture of `camera` (limited with hardLimits() first): per pixel the mean radiance of
// raysPerSide x raysPerSide rays through a stratified grid of the pixel (pixelRay). Rows in
// parallel (oneTBB, in the calling task arena).
GroundTruth groundTruth(const RadianceFn& radiance, const Camera& camera, int width, int height,
                        int raysPerSide = 4);

// Errors of frames against their ground truth, summed over every pixel and channel of every view
// added.
class ErrorMeter {
 public:
  // frame and truth are the same size (throws std::invalid_argument otherwise).
  void add(const Frame& frame, const GroundTruth& truth);
  // sqrt(sum (frame - truth)^2 / sum truth^2), linear radiance.
  double relativeRmse() const;
  // 10 log10(255^2 / MSE) of the 8-bit pictures as shown (default tone map); 99 when they agree.
  double psnr() const;

 private:
  double sq_ = 0, ref_ = 0, sq8_ = 0;
  std::size_t n8_ = 0;
};

// The middle of the values, or the mean of the two middle ones; 0 when empty.
double median(std::vector<double> values);

// The baseline: a plain latlong bilinear ray caster written the straightforward way, scalar:
// per pixel a ray, std::atan2 for longitude and latitude, bilinear on the float RGB equirect
// (columns wrap, rows clamp), rows over oneTBB with the given threads. No SIMD, no tables.
class PlainLatLongCaster {
 public:
  // From a latlong map of any guard band (kept in its file form, guard 0). threads 0: all cores.
  // Throws std::invalid_argument for another layout.
  explicit PlainLatLongCaster(const EnvMap& latlong, int threads = 0);
  ~PlainLatLongCaster();
  PlainLatLongCaster(PlainLatLongCaster&&) noexcept;
  PlainLatLongCaster& operator=(PlainLatLongCaster&&) noexcept;

  int width() const { return w_; }  // of the equirect it samples
  // Renders into out (out.width x out.height, at least 1 x 1; rgb resized when needed).
  void render(const Camera& camera, Frame& out) const;

 private:
  struct Arena;
  int w_ = 0, h_ = 0;
  std::vector<float> rgb_;  // w_ x h_ x 3, row-major, top row first
  std::unique_ptr<Arena> arena_;
};

}  // namespace occ
