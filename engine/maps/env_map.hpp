// An environment map in memory: a layout (engine/geometry/layout.hpp) and its packed image of
// linear RGB radiance in float, row-major, 3 floats a texel. The file form is docs/map-format.md.
#pragma once

#include "engine/geometry/layout.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace occ {

enum class PixelType : std::uint8_t { Half, Float };

// Self-describing attributes stored with every map file (docs/map-format.md).
struct MapMetadata {
  int formatVersion = 1;
  std::string source;       // where the map came from: input file, scene and viewpoint, ...
  std::string createdBy;    // "occ convert", "occ synth", ...
  PixelType pixelType = PixelType::Half;  // on disk
};

struct EnvMap {
  Layout layout;
  std::vector<float> rgb;  // layout.width() * layout.height() * 3
  MapMetadata meta;

  int width() const { return layout.width(); }
  int height() const { return layout.height(); }
  float* texel(int i, int j) { return rgb.data() + (std::size_t(j) * width() + i) * 3; }
  const float* texel(int i, int j) const {
    return rgb.data() + (std::size_t(j) * width() + i) * 3;
  }
  static EnvMap allocate(const Layout& layout) {
    EnvMap m;
    m.layout = layout;
    m.rgb.assign(std::size_t(layout.texelCount()) * 3, 0.0f);
    return m;
  }
};

// Like EnvMap::allocate, but asks the kernel for transparent huge pages for a large image:
// filling a fresh 500 MB image 4 KiB page by page costs seconds on some virtual machines
// (engine/maps/env_map.cpp). Zero-filled like EnvMap::allocate.
EnvMap allocateEnvMap(const Layout& layout);
// The same for any float buffer: v holds n zeros afterwards.
void resizeZeroed(std::vector<float>& v, std::size_t n);

// Called with the fraction done, in [0, 1], from the calling thread; may be empty.
using ProgressFn = std::function<void(double)>;

}  // namespace occ
