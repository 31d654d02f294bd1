// One node's map, converted (engine/tour/build.hpp): occ convert's steps (read, NaN/Inf policy,
// resample, pixel type, write) with the node's options, the partial placement and horizon
// correction of its panorama (both done by the maps module: the placement when the photo is
// read, the correction in the resampler's lookup), and the stamp that makes the map
// self-describing.
#include "engine/maps/convert.hpp"
#include "engine/maps/cube_input.hpp"
#include "engine/tour/build.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;

namespace occ {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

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
    const std::int64_t map =
        Layout::fromDelta(c.layout, delta, defaultGuard(c.layout)).texelCount();
    return photo * 12 + map * 18;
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
    po.centrePitchDeg = p.vOffset;
    po.maxBytes = maxBytes;
    src = loadPanoramaOrMap(p.files[0], po, stage(0.0, 0.35));
  }
  BuildResult r;
  r.counts = sanitizeTexels(src, NegativePolicy::Keep);

  const ConvertSpec& c = node.convert;
  const double delta = c.width ? kTwoPi / *c.width : c.delta ? *c.delta : defaultDelta(src);
  const Layout dst = Layout::fromDelta(c.layout, delta, defaultGuard(c.layout));
  if (dst.texelCount() * 12 + std::int64_t(src.rgb.size() * sizeof(float)) > maxBytes)
    throw MapError(node.map + ": a " + std::to_string(dst.width()) + " x " +
                   std::to_string(dst.height()) + " map of node '" + node.id +
                   "' needs more than the memory budget of " + std::to_string(maxBytes >> 20) +
                   " MiB");
  EnvMap out = convert(src, dst, stage(0.35, 0.6), nullptr, kDefaultResampleFilter,
                       horizonRotation(degToRad(p.horizonPitch), degToRad(p.horizonRoll)));
  out.meta.horizonPitchDeg = p.horizonPitch, out.meta.horizonRollDeg = p.horizonRoll;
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
