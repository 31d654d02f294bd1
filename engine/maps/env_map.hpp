// An environment map in memory: a layout (engine/geometry/layout.hpp) and its packed image of
// linear RGB radiance in float, row-major, 3 floats a texel. The file form is docs/map-format.md.
#pragma once

#include "engine/geometry/layout.hpp"
#include "engine/io/progress.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace occ {

enum class PixelType : std::uint8_t { Half, Float };

// Self-describing attributes stored with every map file (docs/map-format.md).
struct MapMetadata {
  int formatVersion = 1;
  std::string source;       // where the map came from: input file, scene and viewpoint, ...
  std::string createdBy;    // "occ convert", "occ synth", ...
  PixelType pixelType = PixelType::Half;  // on disk
  // What occ convert took from a photograph's metadata (GPano XMP) or its options.
  // occ:heading: the compass heading of the map's forward, degrees east of north, [0, 360).
  std::optional<double> headingDeg;
  // occ:horizonPitch, occ:horizonRoll: the horizon correction applied, degrees (horizonRotation).
  double horizonPitchDeg = 0.0, horizonRollDeg = 0.0;
  // occ:coveredYaw, occ:coveredPitch: the part of the sphere a partial panorama covers, in the
  // photograph's frame (before the horizon correction), degrees: yaw from .. to (rightwards),
  // pitch from .. to (upwards). Everything else is black. Absent: the whole sphere.
  struct Covered {
    double yawFrom = -180, yawTo = 180, pitchFrom = -90, pitchTo = 90;
  };
  std::optional<Covered> covered;
};

// std::allocator, except that resize() without a value leaves new floats uninitialised (default-
// instead of value-initialised). A map's image is filled by the threads that compute it; zeroing
// it first, in one thread, is what costs: on a virtual machine every fresh page is a slow fault
// (a fresh 500 MB image took 2 s to zero on the development machine, 0.03 s to overwrite).
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// The texels of a map: resize(n) leaves them undefined, resize(n, 0.0f) or resizeZeroed zeroes.
using TexelBuffer = std::vector<float, DefaultInitAllocator<float>>;

struct EnvMap {
  Layout layout;
  TexelBuffer rgb;  // layout.width() * layout.height() * 3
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

enum class Fill : std::uint8_t { Zero, None };

// Like EnvMap::allocate, but asks the kernel for transparent huge pages for a large image and
// touches its pages from all cores: filling a fresh 500 MB image 4 KiB page by page in one thread
// costs seconds on some virtual machines (engine/maps/env_map.cpp). Zero-filled like
// EnvMap::allocate, or (Fill::None) left for the caller to fill every texel, which then faults the
// pages in from its own threads.
EnvMap allocateEnvMap(const Layout& layout, Fill fill = Fill::Zero);
// The same for any texel buffer: v holds n zeros afterwards (or, Fill::None, n undefined floats).
void resizeZeroed(TexelBuffer& v, std::size_t n, Fill fill = Fill::Zero);

}  // namespace occ
