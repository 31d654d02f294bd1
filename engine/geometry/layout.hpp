// Storage layouts of an environment map (Section 3.2.2 and docs/geometry.md), behind one
// interface: `Layout`. Each layout packs its parts into one 2D image of width() x height() texels;
// pixel coordinates are continuous, texel (i, j) spans [i, i+1) x [j, j+1), its centre at
// (i + 0.5, j + 0.5), x to the right, y down. Every layout except the file form of `latlong` keeps
// a guard band of `guard` texels around each part, filled with the directions the part's
// parametrisation extends to, so that bilinear and bicubic taps never leave valid data and never
// wrap (docs/map-format.md draws the packing).
//
// The ray caster's hot path calls the mapping structs directly (Layout::visit picks one per
// frame); every other user goes through Layout's methods. Both run the same code.
#pragma once

#include "engine/geometry/direction.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace occ {

enum class LayoutKind : std::uint8_t { Cross, Clover, Octahedral, CrossEA, LatLong, Cube };

inline constexpr std::array<LayoutKind, 6> kAllLayouts = {
    LayoutKind::Cross,   LayoutKind::Clover, LayoutKind::Octahedral,
    LayoutKind::CrossEA, LayoutKind::LatLong, LayoutKind::Cube};

// "cross", "clover", "octahedral", "cross-ea", "latlong", "cube": the names used everywhere.
std::string_view layoutName(LayoutKind k);
std::optional<LayoutKind> parseLayoutKind(std::string_view name);
// The guard band a layout keeps by default: 0 for latlong (so files stay W x W/2), 4 otherwise.
int defaultGuard(LayoutKind k);
inline constexpr int kRenderGuard = 4;  // what in-memory maps for rendering always have

// Texel counts from the angular texel size delta (rounded to the nearest integer, at least 1).
int texelsFor(double extent, double delta);

// ---- The mapping structs: small value types, all inline, used by the hot path -------------

// `cross` (Fig. 5-b) and `cross-ea`: the XZ cylinder map above the XY cylinder map, each
// (W + 2G) x (H + 2G). Columns wrap periodically through the guard; rows beyond v = +-1 continue
// the cylinder. cross: v = w / r (Eq. 5), H = round(2 / delta). cross-ea: w itself (the
// direction's axial component), H = round(sqrt 2 / delta), every texel the same solid angle.
struct CrossMapping {
  int W = 0, H = 0, G = 0;
  bool equalArea = false;
  double hMax = 1.0;  // 1 (v) or 1/sqrt(2) (w)

  int width() const { return W + 2 * G; }
  int height() const { return 2 * (H + 2 * G); }
  int blockHeight() const { return H + 2 * G; }

  template <class T>
  Vec2<T> toPixel(const Vec3<T>& d) const {
    const bool xz = std::abs(d.z) >= std::abs(d.y);
    const T side = xz ? d.z : d.y;
    const T axis = xz ? d.y : d.z;
    const T rr = d.x * d.x + side * side;
    T h;
    if (equalArea) {
      h = axis / std::sqrt(rr + axis * axis);  // w = axial component of the unit direction
    } else {
      h = rr > T(0) ? axis / std::sqrt(rr) : T(0);
    }
    T theta = std::atan2(side, d.x);
    if (theta < T(0)) theta += T(kTwoPi);  // may round to 2 pi: still inside the guard columns
    const T x = T(G) + theta * T(W / kTwoPi);
    const T y = T(xz ? 0 : blockHeight()) + T(G) + (T(hMax) - h) * T(H / (2.0 * hMax));
    return {x, y};
  }
  Vec3d direction(double x, double y) const;
  bool used(int i, int j) const;
  double solidAngle(int i, int j) const;
  std::optional<double> solidAngleExact(int i, int j) const;
  bool inGuard(int i, int j) const;
};

// `clover` (Fig. 5-c/d) and `octahedral` (Fig. 6): two squares of N = round(pi / delta) texels a
// side plus guard, side by side: the +X square (x >= 0) left, the -X square right. Local
// coordinates (a, b) in [-pi/2, pi/2]^2, a to the right (towards +Z), b up (towards +Y);
// x' = x on the +X square, -x on the -X square.
//   clover XZ part: a = atan2(z, x'), b = v_xz; XY part: b = atan2(y, x'), a = v_xy.
//   octahedral: the same angles, with v scaled by the warp |angle| / sin|angle| so that each
//   leaf's curved edge becomes the square's diagonal (sinXOverX near 0).
struct CloverMapping {
  int N = 0, G = 0;
  bool octahedral = false;

  int width() const { return 2 * (N + 2 * G); }
  int height() const { return N + 2 * G; }

  template <class T>
  Vec2<T> toPixel(const Vec3<T>& d) const {
    const bool plusX = !(d.x < T(0));
    const T xp = plusX ? d.x : -d.x;
    T a, b;
    if (std::abs(d.z) >= std::abs(d.y)) {  // XZ owner: angle a, height b
      const T r = std::sqrt(xp * xp + d.z * d.z);
      a = std::atan2(d.z, xp);
      b = r > T(0) ? d.y / r : T(0);
      if (octahedral) b /= sinXOverX(a);
    } else {  // XY owner: angle b, height a
      const T r = std::sqrt(xp * xp + d.y * d.y);
      b = std::atan2(d.y, xp);
      a = d.z / r;
      if (octahedral) a /= sinXOverX(b);
    }
    const T scale = T(N / kPi);
    const T x = T(plusX ? 0 : N + 2 * G) + T(G) + (a + T(kHalfPi)) * scale;
    const T y = T(G) + (T(kHalfPi) - b) * scale;
    return {x, y};
  }
  Vec3d direction(double x, double y) const;
  bool used(int i, int j) const;
  double solidAngle(int i, int j) const;
  std::optional<double> solidAngleExact(int i, int j) const;
  bool inGuard(int i, int j) const;
  // Local (a, b) of a pixel coordinate and which square (0: +X, 1: -X).
  void local(double x, double y, int& square, double& a, double& b) const;
};

// `latlong`: W = round(2 pi / delta), H = round(pi / delta), plus guard (0 in files). Hugin's
// convention: u = (lambda / 2pi + 0.5) W, v = (0.5 - phi / pi) H. Guard rows continue over the
// pole (phi beyond +-pi/2), guard columns wrap.
struct LatLongMapping {
  int W = 0, H = 0, G = 0;

  int width() const { return W + 2 * G; }
  int height() const { return H + 2 * G; }

  template <class T>
  Vec2<T> toPixel(const Vec3<T>& d) const {
    const T lambda = std::atan2(d.x, -d.z);
    const T phi = std::atan2(d.y, std::sqrt(d.x * d.x + d.z * d.z));
    return {T(G) + (lambda * T(1.0 / kTwoPi) + T(0.5)) * T(W),
            T(G) + (T(0.5) - phi * T(1.0 / kPi)) * T(H)};
  }
  Vec3d direction(double x, double y) const;
  bool used(int i, int j) const { return !inGuard(i, j); }
  double solidAngle(int i, int j) const;
  std::optional<double> solidAngleExact(int i, int j) const;
  bool inGuard(int i, int j) const { return i < G || j < G || i >= G + W || j >= G + H; }
};

// `cube`: six faces of N = round(2 / delta) texels a side plus guard, in a strip in OpenGL's
// order +X, -X, +Y, -Y, +Z, -Z, each face with OpenGL's (s, t) orientation (t down).
struct CubeMapping {
  int N = 0, G = 0;

  int width() const { return 6 * (N + 2 * G); }
  int height() const { return N + 2 * G; }

  template <class T>
  Vec2<T> toPixel(const Vec3<T>& d) const {
    const T ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    int face;
    T sc, tc, ma;
    if (ax >= ay && ax >= az) {
      face = d.x >= T(0) ? 0 : 1;
      ma = ax;
      sc = d.x >= T(0) ? -d.z : d.z;
      tc = -d.y;
    } else if (ay >= az) {
      face = d.y >= T(0) ? 2 : 3;
      ma = ay;
      sc = d.x;
      tc = d.y >= T(0) ? d.z : -d.z;
    } else {
      face = d.z >= T(0) ? 4 : 5;
      ma = az;
      sc = d.z >= T(0) ? d.x : -d.x;
      tc = -d.y;
    }
    const T inv = ma > T(0) ? T(1) / ma : T(0);
    const T half = T(0.5) * T(N);
    return {T(face * (N + 2 * G) + G) + (sc * inv + T(1)) * half, T(G) + (tc * inv + T(1)) * half};
  }
  Vec3d direction(double x, double y) const;
  bool used(int i, int j) const { return !inGuard(i, j); }
  double solidAngle(int i, int j) const;
  std::optional<double> solidAngleExact(int i, int j) const;
  bool inGuard(int i, int j) const;
};

// ---- The interface --------------------------------------------------------------------------

class Layout {
 public:
  Layout() = default;
  // From the angular texel size delta (radians) and a guard band (texels).
  static Layout fromDelta(LayoutKind kind, double delta, int guard);
  static Layout fromDelta(LayoutKind kind, double delta) {
    return fromDelta(kind, delta, defaultGuard(kind));
  }
  // `--width N`: delta = 2 pi / N, whatever the layout.
  static Layout fromWidth(LayoutKind kind, int width, int guard) {
    return fromDelta(kind, kTwoPi / width, guard);
  }

  LayoutKind kind() const { return kind_; }
  std::string_view name() const { return layoutName(kind_); }
  double delta() const { return delta_; }
  int guard() const { return guard_; }
  int width() const;   // of the packed image, guard included
  int height() const;  // of the packed image, guard included
  std::int64_t texelCount() const { return std::int64_t(width()) * height(); }
  // The same layout and delta with another guard band.
  Layout withGuard(int guard) const { return fromDelta(kind_, delta_, guard); }

  // Unit direction through a pixel coordinate (texel centres at +0.5), guard band included.
  Vec3d direction(double x, double y) const;
  Vec3d texelDirection(int i, int j) const { return direction(i + 0.5, j + 0.5); }
  // Continuous pixel coordinates of a direction (any finite non-zero vector; zero or NaN: those
  // of kForward). Always at least `guard` texels inside the image's border except for latlong's
  // poles.
  Vec2d toPixel(const Vec3d& d) const;
  // The used region: texels that own their direction (statistics count only these).
  bool used(int i, int j) const;
  bool inGuard(int i, int j) const;
  // Solid angle of a texel as the paper measures it: Jacobian at the centre times the texel's
  // area in map coordinates (Table 1).
  double solidAngle(int i, int j) const;
  // The exact integral over the texel where a closed form exists (not octahedral).
  std::optional<double> solidAngleExact(int i, int j) const;

  // Calls f with the concrete mapping struct: the hot path's one dispatch per frame.
  template <class F>
  decltype(auto) visit(F&& f) const {
    switch (kind_) {
      case LayoutKind::Cross:
      case LayoutKind::CrossEA:
        return f(cross_);
      case LayoutKind::Clover:
      case LayoutKind::Octahedral:
        return f(clover_);
      case LayoutKind::LatLong:
        return f(latlong_);
      case LayoutKind::Cube:
      default:
        return f(cube_);
    }
  }

  bool operator==(const Layout& o) const {
    return kind_ == o.kind_ && width() == o.width() && height() == o.height() &&
           guard_ == o.guard_;
  }

 private:
  LayoutKind kind_ = LayoutKind::Cross;
  double delta_ = 0.0;
  int guard_ = 0;
  CrossMapping cross_;
  CloverMapping clover_;
  LatLongMapping latlong_;
  CubeMapping cube_;
};

}  // namespace occ
