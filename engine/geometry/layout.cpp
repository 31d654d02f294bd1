#include "engine/geometry/layout.hpp"

#include <algorithm>
#include <stdexcept>

namespace occ {

std::string_view layoutName(LayoutKind k) {
  switch (k) {
    case LayoutKind::Cross: return "cross";
    case LayoutKind::Clover: return "clover";
    case LayoutKind::Octahedral: return "octahedral";
    case LayoutKind::CrossEA: return "cross-ea";
    case LayoutKind::LatLong: return "latlong";
    case LayoutKind::Cube: return "cube";
  }
  return "?";
}

std::optional<LayoutKind> parseLayoutKind(std::string_view name) {
  for (LayoutKind k : kAllLayouts)
    if (layoutName(k) == name) return k;
  return std::nullopt;
}

int defaultGuard(LayoutKind k) { return k == LayoutKind::LatLong ? 0 : kRenderGuard; }

int texelsFor(double extent, double delta) {
  if (!(delta > 0.0) || !std::isfinite(delta)) throw std::invalid_argument("delta must be > 0");
  const double n = std::round(extent / delta);
  if (n > 1e6) throw std::invalid_argument("delta too small: more than 1e6 texels a side");
  return std::max(1, int(n));
}

// ---- cross / cross-ea --------------------------------------------------------------------

Vec3d CrossMapping::direction(double x, double y) const {
  const bool xy = y >= blockHeight();
  const double yl = y - (xy ? blockHeight() : 0) - G;
  const double h = hMax - yl * (2.0 * hMax / H);
  const double theta = (x - G) * (kTwoPi / W);
  const Cylinder c = xy ? Cylinder::XY : Cylinder::XZ;
  if (!equalArea) return fromCylinder(c, theta, h);
  const double w = std::clamp(h, -1.0, 1.0);
  const double r = std::sqrt(1.0 - w * w);
  const Vec3d p = xy ? Vec3d{r * std::cos(theta), r * std::sin(theta), w}
                     : Vec3d{r * std::cos(theta), w, r * std::sin(theta)};
  return safeNormalize(p);
}

bool CrossMapping::inGuard(int i, int j) const {
  const int jl = j % blockHeight();
  return i < G || i >= G + W || jl < G || jl >= G + H;
}

bool CrossMapping::used(int i, int j) const {
  if (inGuard(i, j)) return false;
  const Cylinder c = j >= blockHeight() ? Cylinder::XY : Cylinder::XZ;
  const Vec3d d = direction(i + 0.5, j + 0.5);
  // The used region is where the cylinder owns the direction (Eq. 7); decided by the same
  // ownership rule as every lookup, so the mask and the lookups can never disagree.
  return ownerCylinder(d) == c;
}

double CrossMapping::solidAngle(int i, int j) const {
  const double dTheta = kTwoPi / W, dh = 2.0 * hMax / H;
  if (equalArea) return dTheta * dh;  // Archimedes: dOmega = dtheta dw
  const double jl = (j % blockHeight()) - G + 0.5;
  const double v = 1.0 - jl * dh;
  (void)i;
  return dTheta * dh / std::pow(1.0 + v * v, 1.5);
}

std::optional<double> CrossMapping::solidAngleExact(int i, int j) const {
  const double dTheta = kTwoPi / W, dh = 2.0 * hMax / H;
  if (equalArea) return dTheta * dh;
  const double jl = (j % blockHeight()) - G;
  const double v0 = 1.0 - jl * dh, v1 = 1.0 - (jl + 1) * dh;
  auto F = [](double v) { return v / std::sqrt(1.0 + v * v); };
  (void)i;
  return dTheta * std::abs(F(v0) - F(v1));
}

// ---- clover / octahedral ------------------------------------------------------------------

void CloverMapping::local(double x, double y, int& square, double& a, double& b) const {
  const int side = N + 2 * G;
  square = x >= side ? 1 : 0;
  const double scale = kPi / N;
  a = (x - square * side - G) * scale - kHalfPi;
  b = kHalfPi - (y - G) * scale;
}

Vec3d CloverMapping::direction(double x, double y) const {
  int square;
  double a, b;
  local(x, y, square, a, b);
  Vec3d p;  // local frame: (x', y, z)
  if (std::abs(b) <= std::abs(a)) {
    const double v = octahedral ? b * sinXOverX(a) : b;  // XZ part, angle a
    p = {std::cos(a), v, std::sin(a)};
  } else {
    const double v = octahedral ? a * sinXOverX(b) : a;  // XY part, angle b
    p = {std::cos(b), std::sin(b), v};
  }
  if (square == 1) p.x = -p.x;
  return safeNormalize(p);
}

bool CloverMapping::inGuard(int i, int j) const {
  const int il = i % (N + 2 * G);
  return il < G || il >= G + N || j < G || j >= G + N;
}

bool CloverMapping::used(int i, int j) const {
  if (inGuard(i, j)) return false;
  if (octahedral) return true;  // the warp fills the square
  int square;
  double a, b;
  local(i + 0.5, j + 0.5, square, a, b);
  // XZ leaf |b| <= sin|a|, XY leaf |a| < sin|b| (Eq. 7 in the square's coordinates).
  return std::abs(b) <= std::sin(std::abs(a)) || std::abs(a) < std::sin(std::abs(b));
}

double CloverMapping::solidAngle(int i, int j) const {
  int square;
  double a, b;
  local(i + 0.5, j + 0.5, square, a, b);
  const double area = (kPi / N) * (kPi / N);
  const bool xz = std::abs(b) <= std::abs(a);
  const double angle = xz ? a : b, h = xz ? b : a;
  const double warp = octahedral ? sinXOverX(angle) : 1.0;
  const double v = h * warp;
  return area * warp / std::pow(1.0 + v * v, 1.5);
}

std::optional<double> CloverMapping::solidAngleExact(int i, int j) const {
  if (octahedral) return std::nullopt;  // the warp's integral has no closed form
  int square;
  double a, b;
  local(i + 0.5, j + 0.5, square, a, b);
  const double s = kPi / N;
  const bool xz = std::abs(b) <= std::abs(a);
  const double h = xz ? b : a;
  auto F = [](double v) { return v / std::sqrt(1.0 + v * v); };
  return s * std::abs(F(h + 0.5 * s) - F(h - 0.5 * s));
}

// ---- latlong --------------------------------------------------------------------------------

Vec3d LatLongMapping::direction(double x, double y) const {
  const double lambda = ((x - G) / W - 0.5) * kTwoPi;
  const double phi = (0.5 - (y - G) / H) * kPi;
  return safeNormalize(fromLatLong(lambda, phi));
}

double LatLongMapping::solidAngle(int, int j) const {
  const double phi = (0.5 - (j - G + 0.5) / H) * kPi;
  return (kTwoPi / W) * (kPi / H) * std::cos(phi);
}

std::optional<double> LatLongMapping::solidAngleExact(int, int j) const {
  const double phi0 = (0.5 - double(j - G) / H) * kPi;
  const double phi1 = (0.5 - double(j - G + 1) / H) * kPi;
  return (kTwoPi / W) * std::abs(std::sin(phi0) - std::sin(phi1));
}

// ---- cube -----------------------------------------------------------------------------------

bool CubeMapping::inGuard(int i, int j) const {
  const int il = i % (N + 2 * G);
  return il < G || il >= G + N || j < G || j >= G + N;
}

Vec3d CubeMapping::direction(double x, double y) const {
  const int side = N + 2 * G;
  const int face = std::clamp(int(std::floor(x / side)), 0, 5);
  const double s = (x - face * side - G) / N * 2.0 - 1.0;
  const double t = (y - G) / N * 2.0 - 1.0;
  Vec3d p;
  switch (face) {
    case 0: p = {1, -t, -s}; break;
    case 1: p = {-1, -t, s}; break;
    case 2: p = {s, 1, t}; break;
    case 3: p = {s, -1, -t}; break;
    case 4: p = {s, -t, 1}; break;
    default: p = {-s, -t, -1}; break;
  }
  return safeNormalize(p);
}

double CubeMapping::solidAngle(int i, int j) const {
  const int side = N + 2 * G;
  const double s = ((i % side) - G + 0.5) / N * 2.0 - 1.0;
  const double t = (j - G + 0.5) / N * 2.0 - 1.0;
  const double d = 2.0 / N;
  return d * d / std::pow(1.0 + s * s + t * t, 1.5);
}

std::optional<double> CubeMapping::solidAngleExact(int i, int j) const {
  const int side = N + 2 * G;
  const double s0 = double((i % side) - G) / N * 2.0 - 1.0, s1 = s0 + 2.0 / N;
  const double t0 = double(j - G) / N * 2.0 - 1.0, t1 = t0 + 2.0 / N;
  // Solid angle of the rectangle [0, s] x [0, t] on the plane at distance 1.
  auto A = [](double s, double t) { return std::atan2(s * t, std::sqrt(s * s + t * t + 1.0)); };
  return A(s1, t1) - A(s0, t1) - A(s1, t0) + A(s0, t0);
}

// ---- Layout -----------------------------------------------------------------------------------

Layout Layout::fromDelta(LayoutKind kind, double delta, int guard) {
  if (guard < 0 || guard > 64) throw std::invalid_argument("guard band must be in [0, 64]");
  Layout l;
  l.kind_ = kind;
  l.delta_ = delta;
  l.guard_ = guard;
  switch (kind) {
    case LayoutKind::Cross:
      l.cross_ = {texelsFor(kTwoPi, delta), texelsFor(2.0, delta), guard, false, 1.0};
      break;
    case LayoutKind::CrossEA:
      l.cross_ = {texelsFor(kTwoPi, delta), texelsFor(std::sqrt(2.0), delta), guard, true,
                  1.0 / std::sqrt(2.0)};
      break;
    case LayoutKind::Clover:
    case LayoutKind::Octahedral:
      l.clover_ = {texelsFor(kPi, delta), guard, kind == LayoutKind::Octahedral};
      break;
    case LayoutKind::LatLong:
      l.latlong_ = {texelsFor(kTwoPi, delta), texelsFor(kPi, delta), guard};
      break;
    case LayoutKind::Cube:
      l.cube_ = {texelsFor(2.0, delta), guard};
      break;
  }
  return l;
}

int Layout::width() const {
  return visit([](const auto& m) { return m.width(); });
}
int Layout::height() const {
  return visit([](const auto& m) { return m.height(); });
}
Vec3d Layout::direction(double x, double y) const {
  return visit([&](const auto& m) { return m.direction(x, y); });
}
Vec2d Layout::toPixel(const Vec3d& d) const {
  const Vec3d u = safeNormalize(d);
  return visit([&](const auto& m) { return m.toPixel(u); });
}
bool Layout::used(int i, int j) const {
  return visit([&](const auto& m) { return m.used(i, j); });
}
bool Layout::inGuard(int i, int j) const {
  return visit([&](const auto& m) { return m.inGuard(i, j); });
}
double Layout::solidAngle(int i, int j) const {
  return visit([&](const auto& m) { return m.solidAngle(i, j); });
}
std::optional<double> Layout::solidAngleExact(int i, int j) const {
  return visit([&](const auto& m) { return m.solidAngleExact(i, j); });
}

}  // namespace occ
