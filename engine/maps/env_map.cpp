#include "engine/maps/env_map.hpp"

#include <sys/mman.h>

#include <cstdint>

namespace occ {

void resizeZeroed(std::vector<float>& v, std::size_t n) {
  constexpr std::size_t kHuge = std::size_t(2) << 20;  // 2 MiB, x86-64's huge page
  v.clear();
  v.shrink_to_fit();
  v.reserve(n);  // large blocks come fresh from mmap: untouched, so the advice applies
  const std::size_t bytes = n * sizeof(float);
  if (bytes >= 4 * kHuge) {
    const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
    const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
    // Only advice: where the kernel has no huge pages the image simply gets small ones.
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  }
  v.resize(n, 0.0f);
}

EnvMap allocateEnvMap(const Layout& layout) {
  EnvMap m;
  m.layout = layout;
  resizeZeroed(m.rgb, std::size_t(layout.texelCount()) * 3);
  return m;
}

}  // namespace occ
