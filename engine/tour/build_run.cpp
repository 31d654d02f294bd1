// One node's map, converted (engine/tour/build.hpp): occ convert's steps (read, NaN/Inf policy,
// resample, pixel type, write) with the node's options, the partial placement and horizon
// correction of its panorama, and the stamp that makes the map self-describing.
#include "engine/maps/convert.hpp"
#include "engine/maps/cube_input.hpp"
#include "engine/tour/build.hpp"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <type_traits>

namespace fs = std::filesystem;

namespace occ {

namespace {

// Pannellum's horizon correction (libpannellum's render(): the view's pitch and yaw turned by
// horizonPitch hp and horizonRoll hr before the image is looked up) as a matrix on its frame
// (X forward, Y right, Z up): the image's direction of a levelled direction.
struct Pose {
  double m[3][3];
  Pose(double hp, double hr) {
    const double cp = std::cos(hp), sp = std::sin(hp), cr = std::cos(hr), sr = std::sin(hr);
    const double rows[3][3] = {{cp, sr * sp, cr * sp}, {0.0, cr, -sr}, {-sp, cp * sr, cr * cp}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = rows[i][j];
  }
  // occ's frame (right, up, -forward) in and out.
  Vec3d apply(const Vec3d& d) const {
    const double v[3] = {-d.z, d.x, d.y};
    double r[3];
    for (int i = 0; i < 3; ++i) r[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
    return {r[1], r[2], -r[0]};
  }
};

// Bilinear tap of a map with a guard band of at least 1 (texel centres at +0.5).
void tap(const EnvMap& m, const Vec2d& p, float* out) {
  const double x = p.x - 0.5, y = p.y - 0.5;
  const int x0 = std::clamp(int(std::floor(x)), 0, m.width() - 2);
  const int y0 = std::clamp(int(std::floor(y)), 0, m.height() - 2);
  const double fx = std::clamp(x - x0, 0.0, 1.0), fy = std::clamp(y - y0, 0.0, 1.0);
  const float *a = m.texel(x0, y0), *b = m.texel(x0 + 1, y0), *c = m.texel(x0, y0 + 1),
              *d = m.texel(x0 + 1, y0 + 1);
  for (int k = 0; k < 3; ++k)
    out[k] = float((1 - fy) * ((1 - fx) * a[k] + fx * b[k]) + fy * ((1 - fx) * c[k] + fx * d[k]));
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

EnvMap levelPanorama(const EnvMap& src, double horizonPitch, double horizonRoll, double vOffset) {
  const Pose pose(degToRad(horizonPitch), degToRad(horizonRoll));
  const double shift = degToRad(vOffset);
  const bool latlong = src.layout.kind() == LayoutKind::LatLong;
  const EnvMap guarded = withGuard(src, 2);
  EnvMap out = allocateEnvMap(src.layout, Fill::None);
  out.meta = src.meta;
  // The variant chosen once: with the vertical shift (a partial latlong) or without.
  auto fill = [&](auto shifted) {
    tbb::parallel_for(0, out.height(), [&](int j) {
      for (int i = 0; i < out.width(); ++i) {
        Vec3d d = pose.apply(out.layout.texelDirection(i, j));
        float* o = out.texel(i, j);
        if constexpr (decltype(shifted)::value) {
          // The partial image was placed centred on the horizon; it belongs vOffset higher.
          const Vec2d ll = toLatLong(d);
          const double phi = ll.y - shift;
          if (std::abs(phi) > kHalfPi) {  // beyond the pole: the photo has nothing there
            o[0] = o[1] = o[2] = 0.0f;
            continue;
          }
          d = fromLatLong(ll.x, phi);
        }
        tap(guarded, guarded.layout.toPixel(d), o);
      }
    });
  };
  if (latlong && shift != 0.0)
    fill(std::true_type{});
  else
    fill(std::false_type{});
  return out;
}

std::int64_t buildMemoryEstimate(const TourNode& node) {
  const PanoramaSource& p = *node.panorama;
  try {
    std::int64_t photo = 0;
    double delta = 0;
    for (const auto& f : p.files) {
      if (f.empty()) continue;
      const auto [w, h] = imageDimensions(f);
      photo = std::max<std::int64_t>(photo, std::int64_t(w) * h);
      // The source's own resolution: an equirect's 2 pi / W (of the full panorama when partial),
      // a cube face's 2 / N.
      delta = p.kind == PanoramaSource::Kind::Cube ? 2.0 / w : degToRad(p.hfov.value_or(360.0)) / w;
    }
    if (p.kind == PanoramaSource::Kind::Cube) photo *= 6;
    if (p.hfov || p.vfov)
      photo = std::int64_t(kTwoPi / delta) * std::int64_t(kPi / delta);  // the full latlong
    const ConvertSpec& c = node.convert;
    if (c.width) delta = kTwoPi / *c.width;
    if (c.delta) delta = *c.delta;
    const bool level = p.horizonPitch != 0.0 || p.horizonRoll != 0.0 || p.vOffset != 0.0;
    const std::int64_t map =
        Layout::fromDelta(c.layout, delta, defaultGuard(c.layout)).texelCount();
    return photo * 12 * (level ? 2 : 1) + map * 18;
  } catch (const std::exception&) {
    return 0;
  }
}

BuildResult buildNodeMap(const TourNode& node, std::int64_t maxBytes, const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const PanoramaSource& p = *node.panorama;
  std::string missing;
  const auto stamp = buildStamp(node, &missing);  // before reading: see build.hpp
  if (!stamp) throw MapError(missing + ": no such file");
  auto stage = [&](double from, double to) -> ProgressFn {
    if (!progress) return {};
    return [&progress, from, to](double f) { progress(from + (to - from) * f); };
  };

  EnvMap src;
  if (p.kind == PanoramaSource::Kind::Cube) {
    std::array<std::string, kCubeFaceCount> faces;
    for (int f = 0; f < kCubeFaceCount; ++f) faces[f] = p.files[f];
    src = loadCubeFaces(faces, maxBytes, stage(0.0, 0.35));
  } else {
    PanoramaOptions po;
    po.hfovDeg = p.hfov;
    po.vfovDeg = p.vfov;
    po.maxBytes = maxBytes;
    src = loadPanoramaOrMap(p.files[0], po, stage(0.0, 0.35));
  }
  BuildResult r;
  r.counts = sanitizeTexels(src, NegativePolicy::Keep);
  if (p.horizonPitch != 0.0 || p.horizonRoll != 0.0 || p.vOffset != 0.0)
    src = levelPanorama(src, p.horizonPitch, p.horizonRoll, p.vOffset);

  const ConvertSpec& c = node.convert;
  const double delta = c.width ? kTwoPi / *c.width : c.delta ? *c.delta : defaultDelta(src);
  const Layout dst = Layout::fromDelta(c.layout, delta, defaultGuard(c.layout));
  if (dst.texelCount() * 12 + std::int64_t(src.rgb.size() * sizeof(float)) > maxBytes)
    throw MapError(node.map + ": a " + std::to_string(dst.width()) + " x " +
                   std::to_string(dst.height()) + " map of node '" + node.id +
                   "' needs more than the memory budget of " + std::to_string(maxBytes >> 20) +
                   " MiB");
  EnvMap out = convert(src, dst, stage(0.35, 0.6));
  src = EnvMap();  // free the photo before the map is written
  if (c.pixelType) {
    out.meta.pixelType = *c.pixelType;
    r.pixelReason =
        *c.pixelType == PixelType::Half ? "half: as the tour asks" : "float: as the tour asks";
  } else {
    const PixelTypeChoice choice = chooseMapPixelType(out);
    out.meta.pixelType = choice.type;
    r.pixelReason = choice.reason;
  }
  out.meta.source = *stamp;
  out.meta.createdBy = "occ build";
  std::error_code ec;
  fs::create_directories(fs::path(node.map).parent_path(), ec);
  writeMap(out, node.map, stage(0.6, 1.0));
  r.layout = dst;
  r.pixelType = out.meta.pixelType;
  r.seconds = secondsSince(t0);
  return r;
}

}  // namespace occ
