#include "engine/render/measure.hpp"

#include "engine/render/tonemap.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace occ {

GroundTruth groundTruth(const RadianceFn& radiance, const Camera& camera0, int width, int height,
                        int raysPerSide) {
  if (width < 1 || height < 1 || raysPerSide < 1)
    throw std::invalid_argument("groundTruth: the size and the rays per side must be positive");
  GroundTruth t;
  t.frame.width = width, t.frame.height = height;
  t.frame.rgb.assign(std::size_t(width) * height * 3, 0.0f);
  const Camera camera = applyLimits(camera0, hardLimits());
  const int n = raysPerSide;
  tbb::parallel_for(0, height, [&](int y) {
    for (int x = 0; x < width; ++x) {
      double s[3] = {0, 0, 0};
      for (int q = 0; q < n * n; ++q) {
        const Vec3d d =
            pixelRay(camera, width, height, x + ((q % n) + 0.5) / n, y + ((q / n) + 0.5) / n);
        const glm::vec3 L = radiance(d);
        for (int c = 0; c < 3; ++c) s[c] += L[c];
      }
      for (int c = 0; c < 3; ++c)
        t.frame.rgb[(std::size_t(y) * width + x) * 3 + c] = float(s[c] / double(n * n));
    }
  });
  toneMapToSrgb8(t.frame, 0.0, kDefaultToneMap, t.shown);
  return t;
}

void ErrorMeter::add(const Frame& f, const GroundTruth& truth) {
  const Frame& t = truth.frame;
  if (f.width != t.width || f.height != t.height || f.rgb.size() != t.rgb.size())
    throw std::invalid_argument("ErrorMeter: the frame and its ground truth differ in size");
  for (std::size_t k = 0; k < f.rgb.size(); ++k) {
    const double d = double(f.rgb[k]) - t.rgb[k];
    sq_ += d * d;
    ref_ += double(t.rgb[k]) * t.rgb[k];
  }
  std::vector<std::uint8_t> shown;
  toneMapToSrgb8(f, 0.0, kDefaultToneMap, shown);
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const double d = double(shown[k]) - truth.shown[k];
    sq8_ += d * d;
  }
  n8_ += shown.size();
}

double ErrorMeter::relativeRmse() const {
  return std::sqrt(sq_ / std::max(ref_, 1e-300));
}

double ErrorMeter::psnr() const {
  const double mse = sq8_ / double(std::max<std::size_t>(n8_, 1));
  return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct PlainLatLongCaster::Arena {
  tbb::task_arena arena;
};

PlainLatLongCaster::PlainLatLongCaster(const EnvMap& m, int threads)
    : arena_(std::make_unique<Arena>()) {
  if (m.layout.kind() != LayoutKind::LatLong)
    throw std::invalid_argument("PlainLatLongCaster: the map is not a latlong map");
  const int g = m.layout.guard();
  w_ = m.width() - 2 * g, h_ = m.height() - 2 * g;
  rgb_.resize(std::size_t(w_) * h_ * 3);
  for (int j = 0; j < h_; ++j)
    std::copy_n(m.texel(g, g + j), std::size_t(w_) * 3, &rgb_[std::size_t(j) * w_ * 3]);
  if (threads > 0) arena_->arena.initialize(threads);
}

PlainLatLongCaster::~PlainLatLongCaster() = default;
PlainLatLongCaster::PlainLatLongCaster(PlainLatLongCaster&&) noexcept = default;
PlainLatLongCaster& PlainLatLongCaster::operator=(PlainLatLongCaster&&) noexcept = default;

void PlainLatLongCaster::render(const Camera& cam, Frame& out) const {
  const ViewBasis b = cameraBasis(cam);
  const Vec2d e = imagePlaneHalfExtent(cam, out.width, out.height);
  const int w = out.width, h = out.height, W = w_, H = h_;
  const float* rgb = rgb_.data();
  out.rgb.resize(std::size_t(w) * h * 3);
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y < r.end(); ++y) {
        const float sy = float((1.0 - 2.0 * (y + 0.5) / h) * e.y);
        for (int x = 0; x < w; ++x) {
          const float sx = float((2.0 * (x + 0.5) / w - 1.0) * e.x);
          const float dx = float(b.forward.x) + sx * float(b.right.x) + sy * float(b.up.x);
          const float dy = float(b.forward.y) + sx * float(b.right.y) + sy * float(b.up.y);
          const float dz = float(b.forward.z) + sx * float(b.right.z) + sy * float(b.up.z);
          // Longitude and latitude as in Hugin's equirect (docs/geometry.md): forward -Z at the
          // centre column, up at the top row.
          const float lambda = std::atan2(dx, -dz);
          const float phi = std::atan2(dy, std::sqrt(dx * dx + dz * dz));
          const float u = (lambda * float(1.0 / kTwoPi) + 0.5f) * W - 0.5f;
          const float v = (0.5f - phi * float(1.0 / kPi)) * H - 0.5f;
          const float fu = std::floor(u), fv = std::floor(v);
          const float tx = u - fu, ty = v - fv;
          int i0 = int(fu) % W;
          if (i0 < 0) i0 += W;
          const int i1 = (i0 + 1) % W;
          const int j0 = std::clamp(int(fv), 0, H - 1), j1 = std::clamp(int(fv) + 1, 0, H - 1);
          const float* p00 = &rgb[(std::size_t(j0) * W + i0) * 3];
          const float* p10 = &rgb[(std::size_t(j0) * W + i1) * 3];
          const float* p01 = &rgb[(std::size_t(j1) * W + i0) * 3];
          const float* p11 = &rgb[(std::size_t(j1) * W + i1) * 3];
          float* o = &out.rgb[(std::size_t(y) * w + x) * 3];
          for (int c = 0; c < 3; ++c)
            o[c] = (1 - ty) * ((1 - tx) * p00[c] + tx * p10[c]) +
                   ty * ((1 - tx) * p01[c] + tx * p11[c]);
        }
      }
    });
  });
}

}  // namespace occ
