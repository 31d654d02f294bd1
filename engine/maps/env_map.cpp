#include "engine/maps/env_map.hpp"

#include <sys/mman.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace occ {

namespace {

constexpr std::size_t kHuge = std::size_t(2) << 20;  // 2 MiB, x86-64's huge page

// Reserves n floats in a fresh block and asks for huge pages for it.
void reserveFresh(TexelBuffer& v, std::size_t n) {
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
}

}  // namespace

void resizeZeroed(TexelBuffer& v, std::size_t n, Fill fill) {
  reserveFresh(v, n);
  v.resize(n);  // default-initialised: nothing is written yet
  if (fill == Fill::None) return;
  // Zero in huge-page-sized pieces from every core: the page faults happen in parallel.
  constexpr std::size_t kPiece = kHuge / sizeof(float);
  float* p = v.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, (n + kPiece - 1) / kPiece, 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t k = r.begin(); k != r.end(); ++k) {
                        const std::size_t a = k * kPiece, b = std::min(n, a + kPiece);
                        std::memset(p + a, 0, (b - a) * sizeof(float));
                      }
                    });
}

EnvMap allocateEnvMap(const Layout& layout, Fill fill) {
  EnvMap m;
  m.layout = layout;
  resizeZeroed(m.rgb, std::size_t(layout.texelCount()) * 3, fill);
  return m;
}

}  // namespace occ
