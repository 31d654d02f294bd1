// The window's GPU code against the CPU, in a real OpenGL context (run under Xvfb + Mesa llvmpipe
// by CTest, tests/cli/viewer.cmake): the display pass's tone map against occ::toneMapToSrgb8, and
// the GPU renderer's frames against the CPU ray caster's for every layout and sampling mode, at
// the poles, the seams and the leaf tips, at FOV 0.01 and 179, with supersampling, pixel
// duplication, mip levels and a two-node blend. Not a *_test.cpp: occ_test_viewer runs without
// a display.
#include "src/viewer/gpu_display.hpp"
#include "src/viewer/gpu_renderer.hpp"

#include "engine/maps/tile_source.hpp"
#include "engine/render/streamed_render.hpp"
#include "engine/render/tonemap.hpp"
#include "tests/render/render_test_util.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <thread>

namespace occ::viewer {
namespace {

class Gl : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    try {
      context_ = new HiddenGlContext;
    } catch (const GpuError& e) {
      FAIL() << e.what() << " (run under xvfb-run)";
    }
  }
  static void TearDownTestSuite() {
    delete context_;
    context_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(context_, nullptr); }
  static HiddenGlContext* context_;
};
HiddenGlContext* Gl::context_ = nullptr;

// An 8-bit RGBA framebuffer of w x h to draw the display pass into, read back top row first.
struct Target8 {
  GLuint fbo = 0, rb = 0;
  int w, h;
  Target8(int w_, int h_) : w(w_), h(h_) {
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
    glViewport(0, 0, w, h);
  }
  ~Target8() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(1, &rb);
    glDeleteFramebuffers(1, &fbo);
  }
  std::vector<std::uint8_t> read() const {
    std::vector<std::uint8_t> rows(std::size_t(w) * h * 3), out(rows.size());
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    const std::size_t stride = std::size_t(w) * 3;
    for (int y = 0; y < h; ++y)
      std::copy_n(rows.data() + std::size_t(h - 1 - y) * stride, stride, out.data() + y * stride);
    return out;
  }
};

std::vector<std::uint8_t> displayed(const GpuDisplay& d, GLuint tex, int w, int h, double ev,
                                    ToneMap tm) {
  Target8 t(w, h);
  d.draw(tex, ev, tm);
  return t.read();
}

TEST_F(Gl, TheToneMapShaderIsTheCpuToneMapWithinOneCode) {
  // 1e-6 .. 1e6 over 12 decades (each channel its own phase), then NaN, +-Inf, negatives, 0 and
  // the half-float limit.
  Frame f;
  f.width = 256, f.height = 64;
  const int n = f.width * f.height * 3;
  for (int k = 0; k < n; ++k) f.rgb.push_back(float(std::pow(10.0, -6.0 + 12.0 * k / (n - 1))));
  const float special[] = {std::numeric_limits<float>::quiet_NaN(),
                           INFINITY,
                           -INFINITY,
                           -1.0f,
                           0.0f,
                           -0.0f,
                           65504.0f,
                           65520.0f,
                           1e-30f,
                           3.4e38f};
  for (std::size_t k = 0; k < std::size(special); ++k)
    for (int r = 0; r < 30; ++r) f.rgb[(k * 30 + r) * 7 % n] = special[k];
  GpuDisplay d;
  d.upload(f);
  for (ToneMap tm : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Filmic})
    for (double ev : {-8.0, 0.0, 8.0}) {
      std::vector<std::uint8_t> cpu;
      toneMapToSrgb8(f, ev, tm, cpu);
      const auto gpu = displayed(d, d.texture(), f.width, f.height, ev, tm);
      int worst = 0, differ = 0;
      for (int k = 0; k < n; ++k) {
        const int e = std::abs(int(gpu[k]) - int(cpu[k]));
        worst = std::max(worst, e);
        differ += e > 0;
        if (e > 1 && worst == e)
          ADD_FAILURE() << toneMapName(tm) << " EV " << ev << ": " << f.rgb[k] << " gave "
                        << int(gpu[k]) << ", the CPU " << int(cpu[k]);
      }
      EXPECT_LE(worst, 1) << toneMapName(tm) << " EV " << ev;
      // The codes that differ by one are rare (pow's last bits at a rounding tie).
      EXPECT_LT(differ, n / 100) << toneMapName(tm) << " EV " << ev;
      // NaN, -Inf, negatives give 0; +Inf gives white.
      for (int r = 0; r < 30; ++r) {
        EXPECT_EQ(gpu[std::size_t(r * 7 % n)], 0);
        EXPECT_EQ(gpu[std::size_t((30 + r) * 7 % n)], 255);
      }
    }
}

// PSNR in dB of two frames clamped to [0, 1] (infinite when equal).
double psnr(const Frame& a, const Frame& b) {
  double se = 0;
  for (std::size_t k = 0; k < a.rgb.size(); ++k) {
    const double d =
        std::clamp(double(a.rgb[k]), 0.0, 1.0) - std::clamp(double(b.rgb[k]), 0.0, 1.0);
    se += d * d;
  }
  const double mse = se / double(a.rgb.size());
  return mse > 0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
}
double psnr8(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double se = 0;
  for (std::size_t k = 0; k < a.size(); ++k) se += std::pow(double(a[k]) - double(b[k]), 2.0);
  const double mse = se / double(a.size());
  return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
}

// Detail a few texels across (period about 8 texels at this delta), within [0.1, 0.9]: the
// sampling modes differ visibly, and a lookup off by a texel would show.
Vec3d detail(const Vec3d& d0) {
  const Vec3d d = safeNormalize(d0);
  return {0.5 + 0.4 * std::sin(60.0 * d.x) * std::cos(50.0 * d.y),
          0.5 + 0.4 * std::sin(45.0 * d.z + 20.0 * d.y), 0.5 + 0.4 * std::cos(55.0 * d.y - d.x)};
}

// The GPU draws a map through its tile source (a StreamedMap, as the window's node cache gives
// it); the CPU reference draws the same texels flat (RenderMap: the same levels, nextLevel).
TileCache& testTiles() {
  static TileCache cache(std::int64_t(256) << 20);  // constructed first, so destroyed last
  return cache;
}
std::map<const StreamedMap*, std::shared_ptr<const RenderMap>>& flatOf() {
  static std::map<const StreamedMap*, std::shared_ptr<const RenderMap>> flat;
  return flat;
}
const std::shared_ptr<const StreamedMap>& mapOf(LayoutKind k) {
  TileCache& tiles = testTiles();
  static std::map<LayoutKind, std::shared_ptr<const StreamedMap>> maps;
  auto& m = maps[k];
  if (!m) {
    EnvMap env = testing::analyticMap(k, kTwoPi / 512, detail);
    m = tiles.open(memoryTileSource(env, tiles.tileSize()));
    flatOf()[m.get()] = RenderMap::prepare(std::move(env));
  }
  return m;
}
const RenderMap& flat(const std::shared_ptr<const StreamedMap>& m) {
  return *flatOf().at(m.get());
}

struct View {
  const char* name;
  Camera cam;
};
// Straight ahead, the poles, the cross's seam (+X, theta = 0) and latlong's (+Z), the clover's
// leaf tips and square edges (|y| = |z|, x = 0), the cube's corners, and the FOV extremes.
const View kViews[] = {
    {"ahead", {0, 0, 90}},           {"pole +90", {30, 90, 100}}, {"pole -90", {-60, -90, 100}},
    {"seam +X", {90, 0, 60}},        {"seam +Z", {180, 0, 60}},   {"leaf tip", {0, 45, 40}},
    {"leaf tip -X", {-90, -45, 40}}, {"corner", {45, 35.26, 50}}, {"fov 0.01", {90, 0.5, 0.01}},
    {"fov 179", {10, 20, 179}},
};

const int kW = 160, kH = 100;

void expectSame(GpuRenderer& gpu, GpuDisplay& display, const std::vector<GpuLayer>& layers,
                const RenderOptions& o, const std::string& what) {
  Frame cpu, one;
  for (std::size_t k = 0; k < layers.size(); ++k) {
    renderFrame(flat(layers[k].map), layers[k].camera, o, kW, kH, one);
    if (k == 0) cpu = one, cpu.rgb.assign(one.rgb.size(), 0.0f);
    for (std::size_t i = 0; i < one.rgb.size(); ++i) cpu.rgb[i] += layers[k].scale * one.rgb[i];
  }
  gpu.render(layers, o, kW, kH, true);
  Frame g;
  gpu.readLinear(g);
  ASSERT_EQ(g.rgb.size(), cpu.rgb.size());
  EXPECT_GE(psnr(g, cpu), 45.0) << what;
  // The pictures as the window shows them (its --no-hud screenshots): each through the display.
  display.upload(cpu);
  const auto shownCpu = displayed(display, display.texture(), kW, kH, 0.0, kDefaultToneMap);
  const auto shownGpu = displayed(display, gpu.texture(), kW, kH, 0.0, kDefaultToneMap);
  EXPECT_GE(psnr8(shownGpu, shownCpu), 40.0) << what;
}

TEST_F(Gl, TheGpuRendererDrawsTheCasterFrameForEveryLayoutModeAndView) {
  GpuRenderer gpu(std::int64_t(256) << 20, testTiles().tileSize());
  GpuDisplay display;
  for (LayoutKind k : kAllLayouts)
    for (Sampling s :
         {Sampling::Point, Sampling::U, Sampling::V, Sampling::Bilinear, Sampling::Bicubic})
      for (const View& v : kViews) {
        RenderOptions o;
        o.sampling = s;
        expectSame(gpu, display, {{mapOf(k), v.cam, 1.0f}}, o,
                   std::string(layoutName(k)) + " " + std::string(samplingName(s)) + " " + v.name);
      }
}

TEST_F(Gl, TheGpuRendererMatchesWithSupersamplingDuplicationPresetsAndBlends) {
  GpuRenderer gpu(std::int64_t(256) << 20, testTiles().tileSize());
  GpuDisplay display;
  for (LayoutKind k : kAllLayouts) {
    for (const char* preset : {"fast", "balanced", "accurate"}) {
      const RenderOptions o = qualityPreset(preset);
      expectSame(gpu, display, {{mapOf(k), {20, 10, 70}, 1.0f}}, o,
                 std::string(layoutName(k)) + " " + preset);
    }
    for (int ss : {2, 8}) {
      RenderOptions o;
      o.supersamples = ss;
      expectSame(gpu, display, {{mapOf(k), {-30, -60, 120}, 1.0f}}, o,
                 std::string(layoutName(k)) + " ss" + std::to_string(ss));
    }
  }
  // A transition: two nodes (different layouts, cameras, weights and exposures) summed.
  RenderOptions o;
  expectSame(gpu, display,
             {{mapOf(LayoutKind::Cross), {10, 5, 80}, 0.3f},
              {mapOf(LayoutKind::Octahedral), {40, -5, 60}, 0.7f * 2.0f}},
             o, "blend cross + octahedral");
}

TEST_F(Gl, TheGpuRendererPicksTheCastersMipLevel) {
  // At FOV 179 on 160 pixels the view minifies the map: a coarser level, the same as the CPU's.
  const auto& map = mapOf(LayoutKind::Cross);
  RenderOptions o;
  ASSERT_GT(mipLevelFor(flat(map), {0, 0, 179}, o, kW, kH), 0);
  ASSERT_EQ(mipLevelFor(*map, {0, 0, 179}, o, kW, kH),
            mipLevelFor(flat(map), {0, 0, 179}, o, kW, kH));
  GpuRenderer gpu(std::int64_t(256) << 20, testTiles().tileSize());
  GpuDisplay display;
  expectSame(gpu, display, {{map, {0, 0, 179}, 1.0f}}, o, "mip");
  o.mipmap = false;
  expectSame(gpu, display, {{map, {0, 0, 179}, 1.0f}}, o, "no mip");
}

TEST_F(Gl, CoarsestLevelsBeyondTheBudgetAreAGpuError) {
  const auto& map = mapOf(LayoutKind::Cross);
  const int T = testTiles().tileSize();
  // Less than one slot of T + 2 * border texels a side.
  EXPECT_THROW(GpuRenderer(std::int64_t(T) * T * 16, T), GpuError);
  GpuRenderer small(1 << 20, T);  // 1 MiB: 14 slots of 68 x 68, fewer than the resident tiles
  ASSERT_LT(small.atlas().slotCount(),
            int(map->tileCount() - map->firstTile(map->residentLevel())));
  EXPECT_LE(small.atlas().atlasBytes(), 1 << 20);
  RenderOptions o;
  try {
    small.render({{map, {0, 0, 90}, 1.0f}}, o, kW, kH, true);
    FAIL() << "no GpuError";
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("budget of 1 MiB"), std::string::npos) << e.what();
  }
}

// A map whose streamed levels are larger than the atlas: each view first draws coarser (from the
// always-resident levels, the CPU's streamed frame to 45 dB, never black), then, frame by frame
// as its tiles load and upload, the caster's sharp frame; views in turn evict the older ones'
// tiles, and the atlas stays within its budget.
TEST_F(Gl, AMapLargerThanTheAtlasStreamsThroughIt) {
  EnvMap env = testing::analyticMap(LayoutKind::Cross, kTwoPi / 2048, detail);
  TileCache cache(std::int64_t(128) << 20);
  const auto flatMap = RenderMap::prepare(env);
  const auto map = cache.open(memoryTileSource(env, cache.tileSize()));
  ASSERT_GE(map->residentLevel(), 2);
  std::int64_t streamedBytes = 0;
  for (int l = 0; l < map->residentLevel(); ++l)
    streamedBytes += map->levels()[std::size_t(l)].layout.texelCount() * 16;
  const std::int64_t budget = std::int64_t(8) << 20;
  ASSERT_GT(streamedBytes, 4 * budget);
  GpuRenderer gpu(budget, cache.tileSize());
  EXPECT_LE(gpu.atlas().atlasBytes(), budget);
  ASSERT_EQ(gpu.atlas().slotCount(), gpu.atlas().maxSlotCount());  // one row: it cannot grow
  GpuDisplay display;
  RenderOptions o;
  o.sampling = Sampling::Bicubic;
  int evictedViews = 0;
  const int yaws[] = {0, 40, 80, 120, 160, 200, 240, 280};
  for (int k = 0; k < int(std::size(yaws)); ++k) {
    const Camera cam{double(yaws[k]), 10.0 * (k % 3) - 10.0, 20};
    ASSERT_EQ(mipLevelFor(*map, cam, o, kW, kH), 0);
    Frame cpu, g;
    renderFrame(*flatMap, cam, o, kW, kH, cpu);
    gpu.render({{map, cam, 1.0f}}, o, kW, kH, false);
    gpu.readLinear(g);
    EXPECT_GT(gpu.missing(), 0) << "view " << k;
    double mean = 0;
    for (float v : g.rgb) mean += v;
    EXPECT_GT(mean / double(g.rgb.size()), 0.2) << "view " << k << " drew black";
    if (k == 0) {
      // Nothing but the resident levels anywhere yet: the CPU's streamed frame, coarser alike.
      Frame streamed;
      streamed.width = kW, streamed.height = kH;
      TileUse use;
      const StreamedFrame sf = renderFrameStreaming(*map, cam, o, streamed, use);
      EXPECT_FALSE(sf.sharp());
      EXPECT_GT(sf.level, sf.viewLevel);  // all of it from a resident coarser level
      EXPECT_GT(sf.missing, 0);
      EXPECT_GE(psnr(g, streamed), 45.0);
      EXPECT_LT(psnr(g, cpu), psnr(g, streamed) - 3.0);
    }
    int frames = 1;
    const int residentBefore = gpu.atlas().residentSlots();
    while (gpu.missing() > 0 && frames < 400) {
      cache.publish();
      cache.endFrame();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      gpu.render({{map, cam, 1.0f}}, o, kW, kH, false);
      EXPECT_LE(gpu.atlas().uploaded(), GpuAtlas::kUploadsPerFrame);
      EXPECT_LE(gpu.atlas().residentSlots(), gpu.atlas().slotCount());
      ++frames;
    }
    cache.publish();
    cache.endFrame();
    ASSERT_EQ(gpu.missing(), 0) << "view " << k << " after " << frames << " frames";
    gpu.readLinear(g);
    EXPECT_GE(psnr(g, cpu), 45.0) << "view " << k;
    display.upload(cpu);
    EXPECT_GE(psnr8(displayed(display, gpu.texture(), kW, kH, 0.0, kDefaultToneMap),
                    displayed(display, display.texture(), kW, kH, 0.0, kDefaultToneMap)),
              40.0)
        << "view " << k;
    if (residentBefore == gpu.atlas().slotCount()) ++evictedViews;
    EXPECT_LE(gpu.atlas().atlasBytes(), budget);
  }
  EXPECT_GE(evictedViews, 2);  // the later views drew in an atlas already full
}

// A view that needs more tiles than the atlas holds beside the map's coarsest levels stays
// coarser. Once the tiles that fit are in and the cache has nothing more loading, the renderer
// says casting again is in vain (the window then stops casting the view), and it is: another
// frame reads, uploads and publishes nothing and draws the same pixels. Never before: while
// tiles load, or for a view the atlas holds (which gets sharp instead).
TEST_F(Gl, AViewLargerThanTheAtlasWaitsInVainOnceNothingMoreCanArrive) {
  EnvMap env = testing::analyticMap(LayoutKind::Cross, kTwoPi / 2048, detail);
  TileCache cache(std::int64_t(128) << 20);
  const auto map = cache.open(memoryTileSource(env, cache.tileSize()));
  const int side = cache.tileSize() + 2 * GpuAtlas::kBorder;
  const int permanent = int(map->tileCount() - map->firstTile(map->residentLevel()));
  // 16 slots beside the coarsest levels: a view within 2 x 2 tiles (with their neighbours, 4 x 4).
  GpuRenderer gpu(std::int64_t(permanent + 16) * side * side * 16, cache.tileSize());
  ASSERT_EQ(gpu.atlas().maxSlotCount(), permanent + 16);
  RenderOptions o;
  const int w = 4 * kW, h = 4 * kH;
  auto frame = [&](const Camera& cam) {
    gpu.render({{map, cam, 1.0f}}, o, w, h, false);
    const int published = cache.publish();
    cache.endFrame();
    return gpu.waitsInVain(cache, published);
  };
  const Camera wide{30, 0, 60};
  ASSERT_EQ(mipLevelFor(*map, wide, o, w, h), 0);
  EXPECT_FALSE(frame(wide));  // its tiles were requested: loads pending
  bool inVain = false;
  int frames = 1;
  for (; frames < 400 && !inVain; ++frames) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    inVain = frame(wide);
    EXPECT_GT(gpu.missing(), 0);
  }
  ASSERT_TRUE(inVain) << "after " << frames << " frames";
  EXPECT_EQ(gpu.atlas().residentSlots(), gpu.atlas().slotCount());  // full
  EXPECT_EQ(cache.pendingLoads(), 0);
  Frame before, after;
  gpu.readLinear(before);
  const std::int64_t read = cache.stats().tilesRead;
  EXPECT_TRUE(frame(wide));
  EXPECT_EQ(gpu.atlas().uploaded(), 0);
  EXPECT_EQ(cache.stats().tilesRead, read);
  gpu.readLinear(after);
  EXPECT_EQ(before.rgb, after.rgb);
  // A view whose tiles the atlas holds (it spans fewer than 2 x 2 tiles): never in vain, until
  // sharp.
  const Camera narrow{200, 0, 2};
  ASSERT_EQ(mipLevelFor(*map, narrow, o, w, h), 0);
  frames = 0;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    EXPECT_FALSE(frame(narrow)) << "frame " << frames;
  } while (gpu.missing() > 0 && ++frames < 400);
  EXPECT_EQ(gpu.missing(), 0);
}

// The atlas starts at GpuAtlas::kInitialBytes and doubles its rows, the tiles in it copied over,
// as a frame needs more slots, never past the budget: a frame needing a third of a 4096-delta
// map's level 0 at once (no mip, FOV 120) grows it, and it and the next view's draw the caster's
// frames.
TEST_F(Gl, TheAtlasGrowsWithinItsBudgetKeepingItsTiles) {
  EnvMap env = testing::analyticMap(LayoutKind::Cross, kTwoPi / 4096, detail);
  TileCache cache(std::int64_t(256) << 20);
  const auto flatMap = RenderMap::prepare(env);
  const auto map = cache.open(memoryTileSource(env, cache.tileSize()));
  const std::int64_t budget = 4 * GpuAtlas::kInitialBytes;
  GpuRenderer gpu(budget, cache.tileSize());
  const int initial = gpu.atlas().slotCount();
  EXPECT_LE(gpu.atlas().atlasBytes(), GpuAtlas::kInitialBytes);
  ASSERT_GT(gpu.atlas().maxSlotCount(), 2 * initial);
  ASSERT_GT(int(map->firstTile(1)), 2 * initial);
  RenderOptions o;
  o.mipmap = false;
  for (const Camera cam : {Camera{0, 0, 120}, Camera{60, 30, 40}}) {
    Frame cpu, g;
    renderFrame(*flatMap, cam, o, kW, kH, cpu);
    gpu.render({{map, cam, 1.0f}}, o, kW, kH, true);
    cache.endFrame();
    EXPECT_EQ(gpu.missing(), 0);
    gpu.readLinear(g);
    EXPECT_GE(psnr(g, cpu), 45.0) << cam.yaw;
  }
  EXPECT_GT(gpu.atlas().slotCount(), initial);
  EXPECT_GT(gpu.atlas().residentSlots(), initial);
  EXPECT_LE(gpu.atlas().atlasBytes(), budget);
}

}  // namespace
}  // namespace occ::viewer
