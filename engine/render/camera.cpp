#include "engine/render/camera.hpp"

#include "engine/diag/format.hpp"

#include <algorithm>
#include <cmath>

namespace occ {

ViewLimits hardLimits() {
  return ViewLimits{};
}

namespace {

// [lo, hi] narrowed to [hardLo, hardHi]; an empty result collapses onto its lower bound.
void narrow(double& lo, double& hi, double hardLo, double hardHi) {
  if (!std::isfinite(lo)) lo = hardLo;
  if (!std::isfinite(hi)) hi = hardHi;
  lo = std::clamp(lo, hardLo, hardHi);
  hi = std::clamp(hi, hardLo, hardHi);
  if (hi < lo) hi = lo;
}

std::string fmt(double v) {
  return formatNumber(v);
}

void appendNote(std::string& note, const std::string& what) {
  note += note.empty() ? what : "; " + what;
}

}  // namespace

ViewLimits intersect(const ViewLimits& tour) {
  const ViewLimits hard = hardLimits();
  ViewLimits r = tour;
  narrow(r.pitchMin, r.pitchMax, hard.pitchMin, hard.pitchMax);
  narrow(r.fovMin, r.fovMax, hard.fovMin, hard.fovMax);
  if (r.yaw) {
    auto [from, to] = *r.yaw;
    if (!std::isfinite(from) || !std::isfinite(to) || to - from >= 360.0) {
      r.yaw.reset();
    } else {
      if (to < from) to = from;
      r.yaw = std::make_pair(from, to);
    }
  }
  return r;
}

Camera applyLimits(const Camera& c, const ViewLimits& limits, std::string* note) {
  std::string n;
  Camera r = c;
  const Camera defaults;
  if (!std::isfinite(r.yaw)) {
    appendNote(n, "yaw " + fmt(r.yaw) + " is not finite: using " + fmt(defaults.yaw));
    r.yaw = defaults.yaw;
  }
  if (!std::isfinite(r.pitch)) {
    appendNote(n, "pitch " + fmt(r.pitch) + " is not finite: using " + fmt(defaults.pitch));
    r.pitch = defaults.pitch;
  }
  if (!std::isfinite(r.fov)) {
    appendNote(n, "fov " + fmt(r.fov) + " is not finite: using " + fmt(defaults.fov));
    r.fov = defaults.fov;
  }
  // wrapDegrees is exact (fmod), so yaw never drifts however many turns it accumulates.
  r.yaw = wrapDegrees(r.yaw);
  if (limits.yaw && !yawInArc(r.yaw, limits.yaw->first, limits.yaw->second)) {
    const double y = clampYawToArc(r.yaw, limits.yaw->first, limits.yaw->second);
    appendNote(n, "yaw " + fmt(r.yaw) + " clamped to " + fmt(y) + " (yaw limits [" +
                      fmt(limits.yaw->first) + ", " + fmt(limits.yaw->second) + "])");
    r.yaw = y;
  }
  if (r.pitch < limits.pitchMin || r.pitch > limits.pitchMax) {
    const double p = std::clamp(r.pitch, limits.pitchMin, limits.pitchMax);
    appendNote(n, "pitch " + fmt(r.pitch) + " clamped to " + fmt(p) + " (pitch limits [" +
                      fmt(limits.pitchMin) + ", " + fmt(limits.pitchMax) + "])");
    r.pitch = p;
  }
  if (r.fov < limits.fovMin || r.fov > limits.fovMax) {
    const double f = std::clamp(r.fov, limits.fovMin, limits.fovMax);
    appendNote(n, "fov " + fmt(r.fov) + " clamped to " + fmt(f) + " (fov limits [" +
                      fmt(limits.fovMin) + ", " + fmt(limits.fovMax) + "])");
    r.fov = f;
  }
  if (note) *note = n;
  return r;
}

ViewBasis cameraBasis(const Camera& c) {
  return viewBasis(degToRad(c.yaw), degToRad(c.pitch));
}

Vec2d imagePlaneHalfExtent(const Camera& c, int width, int height) {
  const double tx = std::tan(0.5 * degToRad(c.fov));
  const double aspect = width > 0 && height > 0 ? double(height) / double(width) : 1.0;
  return {tx, tx * aspect};
}

PixelRays::PixelRays(const Camera& c, int width, int height)
    : basis_(cameraBasis(c)),
      extent_(imagePlaneHalfExtent(c, width, height)),
      width_(width),
      height_(height) {}

Vec3d pixelRay(const Camera& c, int width, int height, double px, double py) {
  return safeNormalize(PixelRays(c, width, height).direction(px, py));
}

std::optional<Vec2d> projectToPixel(const Camera& c, int width, int height, const Vec3d& dir) {
  if (!std::isfinite(dir.x) || !std::isfinite(dir.y) || !std::isfinite(dir.z) ||
      (dir.x == 0.0 && dir.y == 0.0 && dir.z == 0.0))
    return std::nullopt;
  const ViewBasis b = cameraBasis(c);
  const Vec3d d = safeNormalize(dir);
  const double f = glm::dot(d, b.forward);
  if (!(f > 0.0)) return std::nullopt;
  const Vec2d e = imagePlaneHalfExtent(c, width, height);
  const double sx = glm::dot(d, b.right) / f / e.x;
  const double sy = glm::dot(d, b.up) / f / e.y;
  return Vec2d{(sx + 1.0) * 0.5 * width, (1.0 - sy) * 0.5 * height};
}

}  // namespace occ
