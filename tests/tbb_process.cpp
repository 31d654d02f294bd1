// Linked into every test executable: how oneTBB's worker threads live in a test process.
//
// Under ThreadSanitizer the workers are held at none (the calling thread runs every parallel loop
// itself): libtbb is not built with -fsanitize=thread, and its task scheduler hands work between
// threads through atomics TSAN cannot see, so every loop a worker ran would be reported as a
// race. What the sanitizer then checks is the concurrency the project writes itself: the tile
// cache's decoder threads against the frames reading its slots and page tables, the node cache's
// background thread, OpenEXR's thread pool (plain pthreads, which TSAN intercepts).
//
// Otherwise the workers are joined when the process ends (tbb::finalize, from the destructor of
// a static object, which runs before the leak check LeakSanitizer registered at start-up), not
// left to end during exit: the leak check stops every thread, and one in the middle of ending
// crashes it (https://github.com/google/sanitizers/issues/1353). src/main.cpp does the same for
// occ itself.
#include <oneapi/tbb/global_control.h>

#include <new>

namespace {
#if defined(__SANITIZE_THREAD__)
const oneapi::tbb::global_control serialTbb(oneapi::tbb::global_control::max_allowed_parallelism,
                                            1);
#else
struct JoinWorkersAtExit {
  oneapi::tbb::task_scheduler_handle workers{oneapi::tbb::attach{}};
  ~JoinWorkersAtExit() { oneapi::tbb::finalize(workers, std::nothrow); }
};
JoinWorkersAtExit joinWorkersAtExit;
#endif
}  // namespace
