// occ view --bench: fps and input-to-frame latency with synthetic drags through the input code
// path, printed as one JSON line.
#include "src/viewer/viewer.hpp"

#include "engine/render/measure.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <vector>

namespace occ::viewer {

namespace {

struct Measure {
  std::vector<double> movingFrameMs, movingLatencyMs, restLatencyMs, restRenderMs;
};

}  // namespace

void Viewer::benchShow(double& last) {
  const double t = now(), dt = t - last;
  last = t;
  frame(dt);
  glfwSwapBuffers(window_);
  glFinish();
}

// --bench: synthetic drags through ViewerInput, the path the mouse callbacks take. Latency runs
// from handing the event to ViewerInput to glFinish after the swap of the frame that shows it
// (a real event also waits in the window system's queue for the next poll: up to one frame).
void Viewer::bench() {
  const double t00 = now();
  session_.setPrefetchArrivalTiles(false);  // so that the cold transition below is cold
  Measure m;
  std::vector<double> contendedMs, castMs, toneMs, toneOnlyMs;
  double last = now();
  auto show = [&] { benchShow(last); };
  const int W = session_.options().width, H = session_.options().height;
  const double cx = W / 2.0, cy = H / 2.0;
  // The first frame: the map loads, the first rest frame is cast.
  while (input_.restRenders() == 0) {
    show();
    idle();
  }
  // Moving: a steady drag, 4 pixels a frame.
  input_.mouseButton(true, cx, cy, now());
  for (int i = 0; i < 60; ++i) {
    const double te = now();
    input_.mouseMove(cx + 4.0 * (i + 1), cy, te);
    const double t0 = now();
    show();
    glfwPollEvents();
    const double t1 = now();
    m.movingLatencyMs.push_back((t1 - te) * 1e3);
    m.movingFrameMs.push_back((t1 - t0) * 1e3);
    castMs.push_back(lastRenderMs_);
    toneMs.push_back(lastToneMs_);
    toneOnlyMs.push_back(lastToneOnlyMs_);
  }
  // Presenting an unchanged frame: the display pass (tone map), the HUD and the swap, no cast
  // and no upload. A moving frame costs about this plus the cast (plus the upload on the CPU
  // path).
  std::vector<double> presentMs;
  for (int i = 0; i < 20; ++i) {
    const double t0 = now();
    draw();
    glfwSwapBuffers(window_);
    glFinish();
    presentMs.push_back((now() - t0) * 1e3);
  }
  // Let go held still (no fling), five times over.
  double x = cx + 240.0;
  input_.mouseButton(false, x, cy, now() + 1.0);
  for (int rep = 0; rep < 5; ++rep) {
    // The rest job starts 0.15 s after the last move; an input right then meets a cast running.
    const long r0 = input_.restRenders();
    while (!rest_.active && input_.restRenders() == r0) {
      show();
      idle();
    }
    double te = now();
    if (rest_.active) {
      input_.mouseButton(true, x, cy, te);
      input_.mouseMove(x += 8.0, cy, te);
      show();
      contendedMs.push_back((now() - te) * 1e3);
      input_.mouseButton(false, x, cy, now() + 1.0);
    }
    // Now wait the rest frame out (the GPU renderer and a view the rest job cannot take cast it
    // in line: then it is already done; the contended input's job is dropped, not counted).
    while (input_.restRenders() == r0) {
      show();
      idle();
    }
    m.restRenderMs.push_back(lastRenderMs_);
    // From full rest (the full-quality frame on screen), one small drag.
    te = now();
    input_.mouseButton(true, x, cy, te);
    input_.mouseMove(x += 8.0, cy, te);
    show();
    m.restLatencyMs.push_back((now() - te) * 1e3);
    input_.mouseButton(false, x, cy, now() + 1.0);
  }
  const auto mean = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  };
  const auto maxOf = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  };
  const double seconds = now() - t00;
  const std::string cold = benchColdTransition();
  // Two decimals throughout; the tone map runs in the display pass (moving_present), so
  // moving_tonemap_ms is the CPU's share, 0 unless the tone-map shader is missing.
  std::printf(
      "{\"renderer\": \"%s\", \"gl_renderer\": \"%s\", \"width\": %d, \"height\": %d, "
      "\"moving_quality\": \"%s\", \"rest_quality\": \"%s\", "
      "\"moving_fps\": %.2f, \"moving_frame_ms_median\": %.2f, \"moving_cast_ms_median\": %.2f, "
      "\"moving_tonemap_upload_ms_median\": %.2f, \"moving_tonemap_ms_median\": %.2f, "
      "\"moving_present_ms_median\": %.2f, \"moving_latency_ms_median\": %.2f, "
      "\"moving_latency_ms_max\": %.2f, \"rest_cast_ms_median\": %.2f, "
      "\"rest_quality_fps\": %.2f, \"latency_from_rest_ms_median\": %.2f, "
      "\"latency_during_rest_cast_ms_median\": %.2f, \"latency_during_rest_cast_ms_max\": %.2f, "
      "\"seconds\": %.2f%s}\n",
      gpu_ ? "gpu" : "cpu", rendererName().c_str(), W, H,
      qualityName(input_.quality().moving).c_str(), qualityName(input_.quality().rest).c_str(),
      1e3 / mean(m.movingFrameMs), median(m.movingFrameMs), median(castMs), median(toneMs),
      median(toneOnlyMs), median(presentMs), median(m.movingLatencyMs), maxOf(m.movingLatencyMs),
      median(m.restRenderMs), 1e3 / median(m.restRenderMs), median(m.restLatencyMs),
      median(contendedMs), maxOf(contendedMs), seconds, cold.c_str());
  std::fflush(stdout);
}

}  // namespace occ::viewer
