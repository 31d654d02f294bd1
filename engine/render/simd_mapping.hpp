// Lane-wise (SIMD) forms of the layouts' toPixel (engine/geometry/layout.hpp), for the ray
// caster's hot loop. Each function is the batch transcription, branch for branch, of the mapping
// struct's inline template toPixel<T> (a branch becomes a select), so that 8 rays are mapped at
// once. They are written over a value type V that is either float (the scalar path) or an xsimd
// batch of floats; tests/render/raycaster_test.cpp checks them against Layout::toPixel
// (double) on random directions and at the seam, the leaf tips, the poles and the branch cut.
//
// Internal to engine/render: included only by raycaster.cpp (compiled with the SIMD flags).
#pragma once

#include "engine/geometry/layout.hpp"

#include <xsimd/xsimd.hpp>

#include <cmath>

namespace occ::simd {

using Batch = xsimd::batch<float>;
using IBatch = xsimd::batch<std::int32_t>;
inline constexpr int kLanes = int(Batch::size);

// ---- The handful of lane-wise operations, for float and for Batch ---------------------------

inline float vsel(bool c, float a, float b) { return c ? a : b; }
inline Batch vsel(const Batch::batch_bool_type& c, const Batch& a, const Batch& b) {
  return xsimd::select(c, a, b);
}
inline float vabs(float a) { return std::abs(a); }
inline Batch vabs(const Batch& a) { return xsimd::abs(a); }
inline float vsqrt(float a) { return std::sqrt(a); }
inline Batch vsqrt(const Batch& a) { return xsimd::sqrt(a); }
inline float vatan2(float y, float x) { return std::atan2(y, x); }
inline Batch vatan2(const Batch& y, const Batch& x) { return xsimd::atan2(y, x); }
inline float vsin(float a) { return std::sin(a); }
inline Batch vsin(const Batch& a) { return xsimd::sin(a); }
inline float vmin(float a, float b) { return a < b ? a : b; }
inline Batch vmin(const Batch& a, const Batch& b) { return xsimd::min(a, b); }
inline float vmax(float a, float b) { return a > b ? a : b; }
inline Batch vmax(const Batch& a, const Batch& b) { return xsimd::max(a, b); }
inline bool vand(bool a, bool b) { return a && b; }
inline Batch::batch_bool_type vand(const Batch::batch_bool_type& a,
                                   const Batch::batch_bool_type& b) {
  return a && b;
}
inline bool vnot(bool a) { return !a; }
inline Batch::batch_bool_type vnot(const Batch::batch_bool_type& a) { return !a; }

// 1 / sqrt(a) for a > 0. Exact mode: a division by the square root. Fast mode: the hardware
// estimate (12 bits on x86) refined by one Newton step to about 22 bits.
template <bool Fast>
inline float vrsqrt(float a) {
  return 1.0f / std::sqrt(a);
}
template <bool Fast>
inline Batch vrsqrt(const Batch& a) {
  if constexpr (Fast) {
    const Batch r = xsimd::rsqrt(a);
    return r * (Batch(1.5f) - Batch(0.5f) * a * r * r);
  } else {
    return Batch(1.0f) / xsimd::sqrt(a);
  }
}
// 1 / a for a != 0. Fast: the hardware estimate plus one Newton step (about 22 bits).
template <bool Fast, class V>
inline V vrcp(const V& a) {
  if constexpr (Fast && !std::is_same_v<V, float>) {
    const V r = xsimd::reciprocal(a);
    return r * (V(2.0f) - a * r);
  } else {
    return V(1.0f) / a;
  }
}

// atan2(y, x) in (-pi, pi]. Exact: the library's (xsimd's atan2 is within 2 ulp of the true
// value). Fast: an odd degree-11 polynomial for atan on [0, 1] (max error 1.7e-6 rad, measured
// on 200001 points in double) with octant folding and the approximate reciprocal; the total in
// float, rounding included, is bounded by kFastAtan2MaxError (measured by the tests).
inline constexpr double kFastAtan2MaxError = 4e-6;
template <bool Fast, class V>
inline V vatan2f(const V& y, const V& x) {
  if constexpr (!Fast) {
    return vatan2(y, x);
  } else {
    const V ax = vabs(x), ay = vabs(y);
    const V mx = vmax(ax, ay), mn = vmin(ax, ay);
    const V a = vsel(mx > V(0.0f), mn * vrcp<true>(vsel(mx > V(0.0f), mx, V(1.0f))), V(0.0f));
    const V s = a * a;
    V p = V(-0.01172120f);
    p = p * s + V(0.05265332f);
    p = p * s + V(-0.11643287f);
    p = p * s + V(0.19354346f);
    p = p * s + V(-0.33262347f);
    p = p * s + V(0.99997726f);
    V r = p * a;
    r = vsel(ay > ax, V(float(kHalfPi)) - r, r);
    r = vsel(x < V(0.0f), V(float(kPi)) - r, r);
    return vsel(y < V(0.0f), -r, r);
  }
}

// sin(x)/x with its series near 0 (occ::sinXOverX, pbrt's SinXOverX), lane-wise.
template <class V>
inline V vsinXOverX(const V& x) {
  const V x2 = x * x;
  const V safe = vsel(x2 < V(1e-3f), V(1.0f), x);
  return vsel(x2 < V(1e-3f), V(1.0f) - x2 * V(1.0f / 6.0f), vsin(safe) / safe);
}

// ---- The mappings ----------------------------------------------------------------------------

// CrossMapping::toPixel (cross, and cross-ea when EqualArea).
template <bool EqualArea, bool Fast, class V>
inline void toPixel(const CrossMapping& m, const V& x, const V& y, const V& z, V& px, V& py) {
  const auto xz = vabs(z) >= vabs(y);
  const V side = vsel(xz, z, y);
  const V axis = vsel(xz, y, z);
  const V rr = x * x + side * side;
  V h;
  if constexpr (EqualArea) {
    h = axis * vrsqrt<Fast>(rr + axis * axis);
  } else {
    h = vsel(rr > V(0.0f), axis * vrsqrt<Fast>(vsel(rr > V(0.0f), rr, V(1.0f))), V(0.0f));
  }
  V theta = vatan2f<Fast>(side, x);
  theta = vsel(theta < V(0.0f), theta + V(float(kTwoPi)), theta);
  px = V(float(m.G)) + theta * V(float(m.W / kTwoPi));
  py = vsel(xz, V(0.0f), V(float(m.blockHeight()))) + V(float(m.G)) +
       (V(float(m.hMax)) - h) * V(float(m.H / (2.0 * m.hMax)));
}

// CloverMapping::toPixel (clover, and octahedral when Octahedral).
template <bool Octahedral, bool Fast, class V>
inline void toPixel(const CloverMapping& m, const V& x, const V& y, const V& z, V& px, V& py) {
  const auto plusX = vnot(x < V(0.0f));
  const V xp = vabs(x);
  const auto xz = vabs(z) >= vabs(y);
  const V num = vsel(xz, z, y);  // the atan2 numerator: z on the XZ part, y on the XY part
  const V hgt = vsel(xz, y, z);
  const V rr = xp * xp + num * num;
  const V ang = vatan2f<Fast>(num, xp);
  V h = vsel(rr > V(0.0f), hgt * vrsqrt<Fast>(vsel(rr > V(0.0f), rr, V(1.0f))), V(0.0f));
  if constexpr (Octahedral) h = h / vsinXOverX(ang);
  const V a = vsel(xz, ang, h);
  const V b = vsel(xz, h, ang);
  const V scale = V(float(m.N / kPi));
  px = vsel(plusX, V(0.0f), V(float(m.N + 2 * m.G))) + V(float(m.G)) +
       (a + V(float(kHalfPi))) * scale;
  py = V(float(m.G)) + (V(float(kHalfPi)) - b) * scale;
}

// LatLongMapping::toPixel.
template <bool Fast, class V>
inline void toPixel(const LatLongMapping& m, const V& x, const V& y, const V& z, V& px, V& py) {
  // At the poles x = z = 0, where xsimd's atan2(0, -0) is NaN (std::atan2 gives pi): any
  // longitude is right there, take 0.
  V lambda = vatan2f<Fast>(x, -z);
  lambda = vsel(lambda == lambda, lambda, V(0.0f));
  const V phi = vatan2f<Fast>(y, vsqrt(x * x + z * z));
  px = V(float(m.G)) + (lambda * V(float(1.0 / kTwoPi)) + V(0.5f)) * V(float(m.W));
  py = V(float(m.G)) + (V(0.5f) - phi * V(float(1.0 / kPi))) * V(float(m.H));
}

// CubeMapping::toPixel.
template <bool Fast, class V>
inline void toPixel(const CubeMapping& m, const V& x, const V& y, const V& z, V& px, V& py) {
  const V ax = vabs(x), ay = vabs(y), az = vabs(z);
  const auto xMajor = vand(ax >= ay, ax >= az);
  const auto yMajor = vand(vnot(xMajor), ay >= az);
  const V stride = V(float(m.N + 2 * m.G));
  const V face = vsel(xMajor, vsel(x >= V(0.0f), V(0.0f), V(1.0f)),
                      vsel(yMajor, vsel(y >= V(0.0f), V(2.0f), V(3.0f)),
                           vsel(z >= V(0.0f), V(4.0f), V(5.0f))));
  const V ma = vsel(xMajor, ax, vsel(yMajor, ay, az));
  const V sc = vsel(xMajor, vsel(x >= V(0.0f), -z, z), vsel(yMajor, x, vsel(z >= V(0.0f), x, -x)));
  const V tc = vsel(yMajor, vsel(y >= V(0.0f), z, -z), -y);
  const V inv = vsel(ma > V(0.0f), vrcp<Fast>(vsel(ma > V(0.0f), ma, V(1.0f))), V(0.0f));
  const V half = V(0.5f * float(m.N));
  px = face * stride + V(float(m.G)) + (sc * inv + V(1.0f)) * half;
  py = V(float(m.G)) + (tc * inv + V(1.0f)) * half;
}

}  // namespace occ::simd
