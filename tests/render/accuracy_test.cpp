// Accuracy of every mode on the synthetic house against its exact radiance (the scene module's
// radiance function, supersampled per pixel: engine/render/measure.hpp, as `occ bench` measures
// it): each mode within its stated bound, and the modes in the expected order.
#include "engine/render/measure.hpp"
#include "engine/render/raycaster.hpp"
#include "engine/scene/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

namespace occ {
namespace {

struct House {
  Scene scene;
  Vec3d origin;
  std::shared_ptr<const RenderMap> map;
};

const House& house() {
  static const House h = [] {
    House r;
    r.scene = loadScene(std::string(OCC_SOURCE_DIR) + "/tours/house/scene.yaml");
    r.origin = findViewpoint(r.scene, "hall")->position;
    // Width 512 (delta 0.0123 rad), 2 x 2 rays per texel: a small, antialiased map.
    r.map = RenderMap::prepare(
        renderMap(r.scene, r.origin, Layout::fromWidth(LayoutKind::Cross, 512, kRenderGuard), 4));
    return r;
  }();
  return h;
}

// Views that minify the map a little (0.022 rad a pixel against 0.0123 rad a texel, still mip
// level 0), where supersampling has detail to gather, and which miss the sun (its 1e5 radiance
// would make every relative error the sun's).
const Camera kViews[] = {{0, 0, 80}, {120, 20, 80}, {-60, -30, 80}};
constexpr int kW = 64, kH = 40;

// The ground truth of each view: 4 x 4 rays a pixel of the scene's exact radiance.
const std::vector<GroundTruth>& truth() {
  static const std::vector<GroundTruth> t = [] {
    const RadianceFn radiance = [](const Vec3d& d) {
      return occ::radiance(house().scene, house().origin, d);
    };
    std::vector<GroundTruth> r;
    for (const Camera& c : kViews) r.push_back(groundTruth(radiance, c, kW, kH));
    return r;
  }();
  return t;
}

double relRmse(const RenderOptions& o) {
  ErrorMeter e;
  for (std::size_t v = 0; v < std::size(kViews); ++v) {
    Frame f;
    renderFrame(*house().map, kViews[v], o, kW, kH, f);
    e.add(f, truth()[v]);
  }
  return e.relativeRmse();
}

TEST(Accuracy, ViewsMissTheSun) {
  for (const GroundTruth& t : truth())
    for (float v : t.frame.rgb) ASSERT_LT(v, 100.0f);
}

TEST(Accuracy, EachModeWithinItsBoundAndInOrder) {
  auto opts = [](Sampling s, bool dup, int ss, bool fast = false) {
    RenderOptions o;
    o.sampling = s, o.pixelDuplication = dup, o.supersamples = ss, o.fastMath = fast;
    return o;
  };
  struct Mode {
    const char* name;
    RenderOptions o;
    double bound;  // measured (printed by this test, docs/measurements.md) plus 10 %
  };
  const Mode modes[] = {
      {"point", opts(Sampling::Point, false, 1), 0.360},
      {"u", opts(Sampling::U, false, 1), 0.300},
      {"v", opts(Sampling::V, false, 1), 0.357},
      {"bilinear", opts(Sampling::Bilinear, false, 1), 0.314},
      {"bicubic", opts(Sampling::Bicubic, false, 1), 0.279},
      {"bilinear ss4", opts(Sampling::Bilinear, false, 4), 0.148},
      {"bilinear dup", opts(Sampling::Bilinear, true, 1), 0.552},
      {"bilinear fast", opts(Sampling::Bilinear, false, 1, true), 0.314},
      {"point ss4", opts(Sampling::Point, false, 4), 0.261},
  };
  std::map<std::string, double> e;
  for (const Mode& m : modes) {
    e[m.name] = relRmse(m.o);
    std::printf("  %-14s relative RMSE %.4f (bound %.3f)\n", m.name, e[m.name], m.bound);
    EXPECT_LT(e[m.name], m.bound) << m.name;
  }
  EXPECT_LT(e["bilinear"], e["point"]);
  EXPECT_LT(e["u"], e["point"]);
  EXPECT_LT(e["v"], e["point"]);
  EXPECT_LT(e["bilinear ss4"], e["bilinear"]);
  EXPECT_LT(e["point ss4"], e["point"]);
  EXPECT_GT(e["bilinear dup"], e["bilinear"]);
  // Fast math moves lookups by at most 0.02 texel: the error changes by far less than a mode.
  EXPECT_NEAR(e["bilinear fast"], e["bilinear"], 0.002);
}

}  // namespace
}  // namespace occ
