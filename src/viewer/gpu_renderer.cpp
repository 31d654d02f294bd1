// The GPU renderer (gpu_renderer.hpp): textures of the levels, the target, the uniforms of a
// layer. The shader is gpu_occ_shader.cpp.
#include "src/viewer/gpu_renderer.hpp"

#include "engine/render/camera.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace occ::viewer {

namespace {

// The caster's supersampling pattern (engine/render/raycaster.cpp, supersampleOffsets; the
// engine keeps it internal): 4 samples on the rotated grid, other counts on a rank-1 lattice
// with every row and column of the n x n grid holding one sample. tests/viewer/gpu_gl_check.cpp
// checks the GPU frame against the CPU's at 4 and 8 samples.
constexpr int kMaxSamples = 64;
int sampleOffsets(int n, float* xy) {
  n = std::clamp(n, 1, kMaxSamples);
  if (n == 1) {
    xy[0] = xy[1] = 0.5f;
    return 1;
  }
  if (n == 4) {
    const float rx[4] = {0.375f, 0.875f, 0.125f, 0.625f}, ry[4] = {0.125f, 0.375f, 0.625f, 0.875f};
    for (int k = 0; k < 4; ++k) xy[2 * k] = rx[k], xy[2 * k + 1] = ry[k];
    return 4;
  }
  const double target = n / 1.6180339887498949;
  int m = 1;
  for (int c = 1; c < n; ++c)
    if (std::gcd(c, n) == 1 && std::abs(c - target) < std::abs(m - target)) m = c;
  for (int k = 0; k < n; ++k) {
    xy[2 * k] = float((k + 0.5) / n);
    xy[2 * k + 1] = float(((std::int64_t(k) * m) % n + 0.5) / n);
  }
  return n;
}

struct LayoutUniforms {
  int kind = 0, variant = 0;
  float p0[4] = {0, 0, 0, 0};
  float p1 = 0;
};

// The constants of a layout's toPixel, computed in double and rounded once as
// engine/render/simd_mapping.hpp rounds them.
LayoutUniforms layoutUniforms(const Layout& layout) {
  LayoutUniforms u;
  layout.visit([&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    if constexpr (std::is_same_v<M, CrossMapping>) {
      u.kind = 0, u.variant = m.equalArea ? 1 : 0;
      u.p0[0] = float(m.G), u.p0[1] = float(m.W / kTwoPi), u.p0[2] = float(m.blockHeight());
      u.p0[3] = float(m.hMax), u.p1 = float(m.H / (2.0 * m.hMax));
    } else if constexpr (std::is_same_v<M, CloverMapping>) {
      u.kind = 1, u.variant = m.octahedral ? 1 : 0;
      u.p0[0] = float(m.N + 2 * m.G), u.p0[1] = float(m.G), u.p0[2] = float(m.N / kPi);
    } else if constexpr (std::is_same_v<M, LatLongMapping>) {
      u.kind = 2;
      u.p0[0] = float(m.G), u.p0[1] = float(m.W), u.p0[2] = float(m.H);
    } else {
      u.kind = 3;
      u.p0[0] = float(m.N + 2 * m.G), u.p0[1] = float(m.G), u.p0[2] = 0.5f * float(m.N);
    }
  });
  return u;
}

}  // namespace

GpuRenderer::GpuRenderer(std::int64_t budgetBytes) : budget_(budgetBytes) {
  programFor(0, 0, Sampling::Bilinear, false);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxTexture_);
  glGenVertexArrays(1, &vao_);
  glGenFramebuffers(1, &fbo_);
  glGenTextures(1, &target_);
}

const GpuRenderer::Program& GpuRenderer::programFor(int kind, int variant, Sampling s, bool dup) {
  const int key = ((kind * 2 + variant) * 8 + int(s)) * 2 + (dup ? 1 : 0);
  for (const Program& p : programs_)
    if (p.key == key) return p;
  const std::string src = "#version 330 core\n#define KIND " + std::to_string(kind) +
                          "\n#define VARIANT " + std::to_string(variant) + "\n#define SAMPLING " +
                          std::to_string(int(s)) + "\n#define DUP " + std::to_string(dup ? 1 : 0) +
                          "\n" + kOccFragment;
  Program p;
  p.key = key;
  p.id = linkProgram("OCC", kFullScreenVertex, src.c_str());
  const auto at = [&](const char* n) { return glGetUniformLocation(p.id, n); };
  p.level = at("level"), p.size = at("size"), p.p0 = at("p0"), p.p1 = at("p1");
  p.nss = at("nss"), p.offsets = at("offsets"), p.fwd = at("fwd"), p.rgt = at("rgt");
  p.up = at("up"), p.view = at("view"), p.scale = at("scale");
  programs_.push_back(p);
  return programs_.back();
}

GpuRenderer::~GpuRenderer() {
  for (auto& m : maps_) release(m);
  glDeleteTextures(1, &target_);
  glDeleteFramebuffers(1, &fbo_);
  glDeleteVertexArrays(1, &vao_);
  for (const Program& p : programs_) glDeleteProgram(p.id);
}

void GpuRenderer::release(MapTextures& m) {
  for (std::size_t l = 0; l < m.level.size(); ++l)
    if (m.level[l]) glDeleteTextures(1, &m.level[l]), bytes_ -= m.levelBytes[l], m.level[l] = 0;
}

// Drops whole maps, least recently drawn first (never `keep`, the map being drawn), until
// `incoming` more bytes fit the budget; maps the node cache has dropped go first of all.
void GpuRenderer::evict(std::int64_t incoming, const StreamedMap* keep) {
  for (auto& m : maps_)
    if (m.map.expired()) release(m);
  maps_.erase(std::remove_if(maps_.begin(), maps_.end(),
                             [](const MapTextures& m) { return m.map.expired(); }),
              maps_.end());
  while (bytes_ + incoming > budget_) {
    MapTextures* oldest = nullptr;
    for (auto& m : maps_)
      if (m.key != keep && m.lastUse < frame_ &&
          std::any_of(m.level.begin(), m.level.end(), [](GLuint t) { return t != 0; }) &&
          (!oldest || m.lastUse < oldest->lastUse))
        oldest = &m;
    if (!oldest) break;
    release(*oldest);
  }
}

// Level `level` of `source` whole, RGBA float, row-major: its tiles read on every core.
static std::vector<float> readLevel(const TileSource& source, int level) {
  const TileLevel& lv = source.levels()[std::size_t(level)];
  const int w = lv.layout.width(), h = lv.layout.height(), T = source.tileSize();
  std::vector<float> rgba(std::size_t(w) * std::size_t(h) * 4);
  tbb::parallel_for(0, lv.tilesX * lv.tilesY, [&](int k) {
    const int tx = k % lv.tilesX, ty = k / lv.tilesX;
    std::vector<float> tile(std::size_t(T) * std::size_t(T) * 4);
    source.readTile(level, tx, ty, tile.data());
    const int x0 = tx * T, y0 = ty * T, cw = std::min(T, w - x0), ch = std::min(T, h - y0);
    for (int y = 0; y < ch; ++y)
      std::copy_n(tile.data() + std::size_t(y) * T * 4, std::size_t(cw) * 4,
                  rgba.data() + (std::size_t(y0 + y) * w + x0) * 4);
  });
  return rgba;
}

GLuint GpuRenderer::levelTexture(const std::shared_ptr<const StreamedMap>& map, int level) {
  auto it = std::find_if(maps_.begin(), maps_.end(), [&](const MapTextures& m) {
    return m.key == map.get() && !m.map.expired();
  });
  if (it == maps_.end()) {
    evict(0, map.get());
    maps_.push_back({map, map.get(), std::vector<GLuint>(map->levels().size(), 0),
                     std::vector<std::int64_t>(map->levels().size(), 0), frame_});
    it = maps_.end() - 1;
  }
  it->lastUse = frame_;
  GLuint& tex = it->level[std::size_t(level)];
  if (tex) return tex;
  const TileLevel& lv = map->levels()[std::size_t(level)];
  const int w = lv.layout.width(), h = lv.layout.height();
  const std::string what = std::string(lv.layout.name()) + " level " + std::to_string(level) +
                           " (" + std::to_string(w) + " x " + std::to_string(h) + ")";
  if (w > maxTexture_ || h > maxTexture_)
    throw GpuError(what + " exceeds the GPU's largest texture, " + std::to_string(maxTexture_));
  const std::int64_t bytes = std::int64_t(w) * h * 16;
  const StreamedMap* self = map.get();
  evict(bytes, self);
  if (bytes_ + bytes > budget_)
    throw GpuError(what + " does not fit the GPU memory budget of " +
                   std::to_string(budget_ >> 20) + " MiB");
  // it may have moved: evict erases only expired maps, and this one is alive, but find it again.
  it =
      std::find_if(maps_.begin(), maps_.end(), [&](const MapTextures& m) { return m.key == self; });
  while (glGetError() != GL_NO_ERROR) {
  }
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  std::vector<float> rgba;
  try {
    rgba = readLevel(map->source(), level);
  } catch (const std::exception& e) {
    glDeleteTextures(1, &t);
    throw GpuError(what + ": " + e.what());
  }
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, rgba.data());
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
    glDeleteTextures(1, &t);
    throw GpuError(what + ": the texture cannot be allocated (GL error " +
                   std::to_string(unsigned(e)) + ")");
  }
  it->level[std::size_t(level)] = t;
  it->levelBytes[std::size_t(level)] = bytes;
  bytes_ += bytes;
  return t;
}

void GpuRenderer::render(const std::vector<GpuLayer>& layers, const RenderOptions& o, int w,
                         int h) {
  ++frame_;
  if (w != w_ || h != h_) {
    glBindTexture(GL_TEXTURE_2D, target_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target_, 0);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw GpuError("a " + std::to_string(w) + " x " + std::to_string(h) +
                     " RGBA32F render target is not supported");
    w_ = w, h_ = h;
  }
  float offsets[2 * kMaxSamples];
  const int nss = sampleOffsets(o.supersamples, offsets);
  // Textures first: an upload binds textures, and a failure must leave nothing half drawn.
  std::vector<GLuint> tex;
  std::vector<int> levels;
  for (const GpuLayer& l : layers) {
    const int level = mipLevelFor(*l.map, l.camera, o, w, h);
    levels.push_back(level);
    tex.push_back(levelTexture(l.map, level));
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, w, h);
  glClearColor(0.f, 0.f, 0.f, 0.f);
  glClear(GL_COLOR_BUFFER_BIT);
  glBindVertexArray(vao_);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  glBlendEquation(GL_FUNC_ADD);
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const GpuLayer& l = layers[k];
    const Layout& layout = l.map->levels()[std::size_t(levels[k])].layout;
    const LayoutUniforms lu = layoutUniforms(layout);
    const Program& p = programFor(lu.kind, lu.variant, o.sampling, o.pixelDuplication);
    // The caster's View (raycaster.cpp, makeView), in float.
    const Camera c = applyLimits(l.camera, hardLimits());
    const ViewBasis b = cameraBasis(c);
    const Vec2d e = imagePlaneHalfExtent(c, w, h);
    glUseProgram(p.id);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, tex[k]);
    glUniform1i(p.level, 0);
    glUniform1i(p.nss, nss);
    glUniform2fv(p.offsets, nss, offsets);
    glUniform2i(p.size, layout.width(), layout.height());
    glUniform4fv(p.p0, 1, lu.p0);
    glUniform1f(p.p1, lu.p1);
    glUniform3f(p.fwd, float(b.forward.x), float(b.forward.y), float(b.forward.z));
    glUniform3f(p.rgt, float(b.right.x), float(b.right.y), float(b.right.z));
    glUniform3f(p.up, float(b.up.x), float(b.up.y), float(b.up.z));
    glUniform4f(p.view, float(2.0 * e.x / w), float(e.x), float(2.0 * e.y / h), float(e.y));
    glUniform1f(p.scale, l.scale);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  glDisable(GL_BLEND);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void GpuRenderer::readLinear(Frame& out) const {
  out.width = w_, out.height = h_;
  out.rgb.resize(std::size_t(w_) * h_ * 3);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, w_, h_, GL_RGB, GL_FLOAT, out.rgb.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

}  // namespace occ::viewer
