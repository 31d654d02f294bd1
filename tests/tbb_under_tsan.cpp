// Linked into every test executable; does nothing except under ThreadSanitizer. There oneTBB's
// worker threads are held at none (the calling thread runs every parallel loop itself): libtbb
// is not built with -fsanitize=thread, and its task scheduler hands work between threads through
// atomics TSAN cannot see, so every loop a worker ran would be reported as a race. What the
// sanitizer then checks is the concurrency the project writes itself: the tile cache's decoder
// threads against the frames reading its slots and page tables, the node cache's background
// thread, OpenEXR's thread pool (plain pthreads, which TSAN intercepts).
#if defined(__SANITIZE_THREAD__)
#include <oneapi/tbb/global_control.h>

namespace {
const oneapi::tbb::global_control serialTbb(oneapi::tbb::global_control::max_allowed_parallelism,
                                            1);
}  // namespace
#endif
