// The GPU renderer (gpu_renderer.hpp): the target, the programs, the uniforms of a layer. The
// textures are gpu_atlas.cpp's, the shader gpu_occ_shader.cpp.
#include "src/viewer/gpu_renderer.hpp"

#include "engine/render/camera.hpp"
#include "engine/render/raycaster_detail.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <string>

namespace occ::viewer {

namespace {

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

GpuRenderer::GpuRenderer(std::int64_t budgetBytes, int tileSize) {
  const char* fault = std::getenv("OCC_GPU_FAULT");
  const std::string f = fault ? fault : "";
  faultShader_ = f == "shader";
  programFor(0, 0, Sampling::Bilinear, false);
  atlas_ = std::make_unique<GpuAtlas>(budgetBytes, tileSize, f == "texture");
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
                          "\n#define BORDER " + std::to_string(GpuAtlas::kBorder) +
                          "\n#define MAX_LEVELS " + std::to_string(detail::kMaxLevels) + "\n" +
                          (faultShader_ ? "OCC_GPU_FAULT=shader\n" : "") + kOccFragment;
  Program p;
  p.key = key;
  p.id = linkProgram("OCC", kFullScreenVertex, src.c_str());
  const auto at = [&](const char* n) { return glGetUniformLocation(p.id, n); };
  p.atlas = at("atlas"), p.pages = at("pages"), p.level = at("level"), p.levels = at("levels");
  p.size = at("sizes"), p.p0 = at("p0"), p.p1 = at("p1"), p.first = at("first");
  p.tilesX = at("tilesX"), p.tile = at("tile");
  p.nss = at("nss"), p.offsets = at("offsets"), p.fwd = at("fwd"), p.rgt = at("rgt");
  p.up = at("up"), p.view = at("view"), p.scale = at("scale");
  programs_.push_back(p);
  return programs_.back();
}

GpuRenderer::~GpuRenderer() {
  atlas_.reset();
  glDeleteTextures(1, &target_);
  glDeleteFramebuffers(1, &fbo_);
  glDeleteVertexArrays(1, &vao_);
  for (const Program& p : programs_) glDeleteProgram(p.id);
}

void GpuRenderer::render(const std::vector<GpuLayer>& layers, const RenderOptions& o, int w, int h,
                         bool waitForTiles) {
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
  float ox[detail::kMaxSupersamples], oy[detail::kMaxSupersamples];
  float offsets[2 * detail::kMaxSupersamples];
  const int nss = detail::supersampleOffsets(o.supersamples, ox, oy);
  for (int k = 0; k < nss; ++k) offsets[2 * k] = ox[k], offsets[2 * k + 1] = oy[k];
  // Textures first: an upload binds textures, and a failure must leave nothing half drawn.
  atlas_->beginFrame();
  std::vector<GLuint> pages;
  std::vector<int> levels;
  for (const GpuLayer& l : layers) {
    const int level = mipLevelFor(*l.map, l.camera, o, w, h);
    levels.push_back(level);
    pages.push_back(
        atlas_->prepare(l.map, applyLimits(l.camera, hardLimits()), level, w, h, waitForTiles));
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
    const auto& lvs = l.map->levels();
    const int count = std::min(int(lvs.size()), detail::kMaxLevels);
    // Every level's constants: a ray whose tile is missing is mapped through a coarser level.
    float p0[4 * detail::kMaxLevels], p1[detail::kMaxLevels];
    GLint size[2 * detail::kMaxLevels], first[detail::kMaxLevels], tilesX[detail::kMaxLevels];
    LayoutUniforms lu;
    for (int v = 0; v < count; ++v) {
      const Layout& layout = lvs[std::size_t(v)].layout;
      const LayoutUniforms u = layoutUniforms(layout);
      if (v == levels[k]) lu = u;
      std::copy_n(u.p0, 4, p0 + 4 * v);
      p1[v] = u.p1;
      size[2 * v] = layout.width(), size[2 * v + 1] = layout.height();
      first[v] = GLint(l.map->firstTile(v)), tilesX[v] = lvs[std::size_t(v)].tilesX;
    }
    const Program& p = programFor(lu.kind, lu.variant, o.sampling, o.pixelDuplication);
    // The caster's View (raycaster.cpp, makeView), in float.
    const Camera c = applyLimits(l.camera, hardLimits());
    const ViewBasis b = cameraBasis(c);
    const Vec2d e = imagePlaneHalfExtent(c, w, h);
    glUseProgram(p.id);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, atlas_->texture());
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, pages[k]);
    glActiveTexture(GL_TEXTURE0);
    glUniform1i(p.atlas, 0);
    glUniform1i(p.pages, 1);
    glUniform1i(p.level, levels[k]);
    glUniform1i(p.levels, count);
    glUniform2iv(p.size, count, size);
    glUniform4fv(p.p0, count, p0);
    glUniform1fv(p.p1, count, p1);
    glUniform1iv(p.first, count, first);
    glUniform1iv(p.tilesX, count, tilesX);
    glUniform4i(p.tile, std::countr_zero(unsigned(l.map->cache().tileSize())), atlas_->slotSide(),
                atlas_->columns(), 0);
    glUniform1i(p.nss, nss);
    glUniform2fv(p.offsets, nss, offsets);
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
