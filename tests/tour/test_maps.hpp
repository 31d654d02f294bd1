// Tiny in-memory maps for the tour tests: a MapSource whose maps are a constant colour read from
// the file name ("c3.exr" -> radiance 3), failing for names starting with "fail", and holding a
// load of names starting with "slow" until the test opens a gate. No file is ever read.
#pragma once

#include "engine/maps/map_file.hpp"
#include "engine/tour/node_cache.hpp"

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <string>

namespace occ::test {

// A cross layout of 0.1 rad texels: 71 x 56 texels with the guard, a few kB per map.
inline Layout tinyLayout() { return Layout::fromDelta(LayoutKind::Cross, 0.1, kRenderGuard); }

inline EnvMap constantMap(float value, const Layout& layout = tinyLayout()) {
  EnvMap m = EnvMap::allocate(layout);
  for (auto& v : m.rgb) v = value;
  return m;
}

struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  std::atomic<int> waiting{0};
  void release() {
    {
      std::lock_guard<std::mutex> l(m);
      open = true;
    }
    cv.notify_all();
  }
  void pass() {
    ++waiting;
    std::unique_lock<std::mutex> l(m);
    cv.wait(l, [&] { return open; });
  }
};

struct FakeMaps {
  std::atomic<int> loads{0};
  Gate gate;
  Layout layout = tinyLayout();

  MapSource source() {
    MapSource s;
    s.estimateBytes = [this](const std::string&) { return loadPeakBytesEstimate(layout); };
    s.load = [this](const std::string& path) {
      ++loads;
      const std::string stem = std::filesystem::path(path).stem().string();
      if (stem.rfind("fail", 0) == 0) throw MapError(path + ": not an OpenEXR file");
      if (stem.rfind("slow", 0) == 0) gate.pass();
      float value = 1.0f;
      if (!stem.empty() && stem[0] == 'c') value = std::stof(stem.substr(1));
      return constantMap(value, layout);
    };
    return s;
  }
};

}  // namespace occ::test
