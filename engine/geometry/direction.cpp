#include "engine/geometry/direction.hpp"

#include <algorithm>

namespace occ {

double wrapDegrees(double deg) {
  if (!std::isfinite(deg)) return 0.0;
  double r = std::fmod(deg, 360.0);  // exact in binary floating point
  if (r > 180.0) r -= 360.0;
  if (r <= -180.0) r += 360.0;
  return r;
}

namespace {
// Arc length from `from` rightwards to `yaw`, in [0, 360).
double arcOffset(double yaw, double from) {
  double d = std::fmod(yaw - from, 360.0);
  if (d < 0) d += 360.0;
  if (d >= 360.0) d = 0.0;
  return d;
}
}  // namespace

bool yawInArc(double yaw, double from, double to) {
  const double span = to - from;
  if (span >= 360.0) return true;
  if (span < 0.0) return false;
  return arcOffset(yaw, from) <= span + 1e-12;
}

double clampYawToArc(double yaw, double from, double to) {
  if (yawInArc(yaw, from, to)) return wrapDegrees(yaw);
  const double past = arcOffset(yaw, to);     // how far beyond `to`, rightwards
  const double before = arcOffset(from, yaw);  // how far short of `from`
  return wrapDegrees(past <= before ? to : from);
}

Vec3d safeNormalize(const Vec3d& d) {
  if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z)) return kForward;
  const double m = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
  if (!(m > 0.0)) return kForward;
  const Vec3d s = d / m;  // largest component now +-1: squaring can neither underflow nor overflow
  return s / std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z);
}

Vec3d viewDirection(double yaw, double pitch) {
  const double cp = std::cos(pitch);
  return {cp * std::sin(yaw), std::sin(pitch), -cp * std::cos(yaw)};
}

ViewBasis viewBasis(double yaw, double pitch) {
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  ViewBasis b;
  b.forward = {cp * sy, sp, -cp * cy};
  b.right = {cy, 0.0, sy};  // independent of pitch: defined at the poles of the view
  b.up = {-sp * sy, cp, sp * cy};
  return b;
}

Mat3d horizonRotation(double hp, double hr) {
  // Pannellum's matrix on its own frame (X forward, Y right, Z up), rows:
  // {cp, sr sp, cr sp}, {0, cr, -sr}, {-sp, cp sr, cr cp}; occ's frame is (Y, Z, -X) of it.
  const double cp = std::cos(hp), sp = std::sin(hp), cr = std::cos(hr), sr = std::sin(hr);
  const double p[3][3] = {{cp, sr * sp, cr * sp}, {0.0, cr, -sr}, {-sp, cp * sr, cr * cp}};
  // occ (x, y, z) = pannellum (Y, Z, -X): pannellum index and sign of each occ axis.
  const int axis[3] = {1, 2, 0};
  const double sign[3] = {1.0, 1.0, -1.0};
  Mat3d m(0.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[c][r] = sign[r] * sign[c] * p[axis[r]][axis[c]];
  return m;
}

CylinderCoord toCylinder(const Vec3d& d0) {
  const Vec3d d = safeNormalize(d0);
  const Cylinder c = ownerCylinder(d);
  const Vec2d tv = cylinderThetaV(c, d);
  return {c, tv.x, tv.y};
}

Vec3d fromCylinder(Cylinder c, double theta, double v) {
  const Vec3d p = c == Cylinder::XZ ? Vec3d{std::cos(theta), v, std::sin(theta)}
                                    : Vec3d{std::cos(theta), std::sin(theta), v};
  return safeNormalize(p);
}

bool inUsedRegion(Cylinder c, double theta, double v) {
  const double s = std::abs(std::sin(theta));
  return c == Cylinder::XZ ? std::abs(v) <= s : std::abs(v) < s;
}

Vec3d fromLatLong(double lambda, double phi) {
  const double cp = std::cos(phi);
  return {cp * std::sin(lambda), std::sin(phi), -cp * std::cos(lambda)};
}

}  // namespace occ
