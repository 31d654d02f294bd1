// Shared by the streamed ray caster's tests: maps whose every texel differs from its neighbours
// (a tap from the wrong tile or level cannot go unnoticed), and frame comparisons.
#pragma once

#include "engine/maps/levels.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/render/streamed_render.hpp"

#include <cstring>
#include <string>

namespace occ::testing {

// Per channel a different hash of (i, j) in [0.25, 1.25): neighbours differ by up to 1.
inline EnvMap noiseMap(LayoutKind kind, double delta) {
  EnvMap m = EnvMap::allocate(Layout::fromDelta(kind, delta, kRenderGuard));
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i) {
      std::uint32_t h = std::uint32_t(i) * 2654435761u ^ std::uint32_t(j) * 40503u;
      float* t = m.texel(i, j);
      for (int c = 0; c < 3; ++c) {
        h = h * 1664525u + 1013904223u;
        t[c] = 0.25f + float(h >> 8) / float(1 << 24);
      }
    }
  return m;
}

// "" when a and b hold the same bits; otherwise where they first differ.
inline std::string firstDifference(const Frame& a, const Frame& b) {
  if (a.width != b.width || a.height != b.height || a.rgb.size() != b.rgb.size())
    return "sizes differ";
  if (std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) == 0) return "";
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::memcmp(a.pixel(x, y) + c, b.pixel(x, y) + c, sizeof(float)) != 0)
          return "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " +
                 std::to_string(c) + ": " + std::to_string(a.pixel(x, y)[c]) + " vs " +
                 std::to_string(b.pixel(x, y)[c]);
  return "";
}

inline bool samePixel(const Frame& a, const Frame& b, int x, int y) {
  return std::memcmp(a.pixel(x, y), b.pixel(x, y), 3 * sizeof(float)) == 0;
}

}  // namespace occ::testing
