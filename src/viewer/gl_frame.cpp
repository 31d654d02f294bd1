// The viewer's GL frame: one full-screen triangle showing the tone-mapped frame as a texture,
// texel for texel; the upload after tone mapping; reading the picture back for screenshots.
#include "src/viewer/viewer.hpp"

#include "engine/io/image.hpp"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <thread>

namespace occ::viewer {

namespace {

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("occ view: shader does not compile: ") + log);
  }
  return s;
}

// One full-screen triangle sampling the frame texture texel for texel (GL_NEAREST, and the
// frame is exactly the framebuffer's size): what is on screen is the tone-mapped frame itself.
const char* kVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);  // (0,0) (2,0) (0,2)
  // The frame's first row is the top of the picture and the texture's first row is t = 0.
  uv = vec2(p.x, 1.0 - p.y);
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";
const char* kFragment = R"(#version 330 core
in vec2 uv;
out vec4 color;
uniform sampler2D frame;
void main() { color = vec4(texture(frame, uv).rgb, 1.0); }
)";

}  // namespace

void Viewer::initGl() {
  program_ = glCreateProgram();
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  glGenVertexArrays(1, &vao_);
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

void Viewer::deleteGl() {
  glDeleteTextures(1, &texture_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void Viewer::upload() {
  // Exposure is the last step: a new exposure re-tone-maps the frame, it does not re-cast it.
  if (frameDirty_ || shownExposure_ != input_.quality().exposureEv) {
    const double t0 = now();
    toneMapBands(frame_, input_.quality().exposureEv, input_.quality().toneMap, rgb8_);
    shownExposure_ = input_.quality().exposureEv;
    lastToneOnlyMs_ = (now() - t0) * 1e3;
    glBindTexture(GL_TEXTURE_2D, texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (frame_.width != texW_ || frame_.height != texH_) {
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, frame_.width, frame_.height, 0, GL_RGB,
                   GL_UNSIGNED_BYTE, rgb8_.data());
      texW_ = frame_.width, texH_ = frame_.height;
    } else {
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, texW_, texH_, GL_RGB, GL_UNSIGNED_BYTE, rgb8_.data());
    }
    frameDirty_ = false;
    lastToneMs_ = (now() - t0) * 1e3;
  }
}

void Viewer::draw() {
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glViewport(0, 0, fw, fh);
  glClearColor(0.f, 0.f, 0.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  if (texW_ > 0) {
    glUseProgram(program_);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glUniform1i(glGetUniformLocation(program_, "frame"), 0);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (input_.hudVisible()) {
    drawHotspots();
    drawHud();
    drawMiniMap();
  }
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void Viewer::readBack(std::vector<std::uint8_t>& rgb, int& fw, int& fh) {
  glfwGetFramebufferSize(window_, &fw, &fh);
  std::vector<std::uint8_t> rows(std::size_t(fw) * fh * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, fw, fh, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  // OpenGL's rows are bottom up, PNG's top down.
  rgb.resize(rows.size());
  const std::size_t stride = std::size_t(fw) * 3;
  for (int y = 0; y < fh; ++y)
    std::copy_n(rows.data() + std::size_t(fh - 1 - y) * stride, stride, rgb.data() + y * stride);
}

void Viewer::screenshot(const std::string& path) {
  std::vector<std::uint8_t> rgb;
  int w = 0, h = 0;
  readBack(rgb, w, h);
  writeImage(path, w, h, 3, rgb.data(), "png");
}

// occ::toneMapToSrgb8 (the shared tone map, unchanged) over horizontal bands in parallel: at
// 1280x800 on one core it costs several times the fast cast (measured: docs/viewer.md). The band
// buffers are kept, so a stable size allocates nothing.
void Viewer::toneMapBands(const Frame& f, double ev, ToneMap tm, std::vector<std::uint8_t>& out) {
  const int w = f.width, h = f.height;
  const std::size_t n = std::size_t(w) * h * 3;
  out.resize(n);
  const int bands = std::clamp(int(std::thread::hardware_concurrency()) * 2, 1, std::max(h, 1));
  bandFrames_.resize(std::size_t(bands));
  bandRgb8_.resize(std::size_t(bands));
  tbb::parallel_for(0, bands, [&](int b) {
    const int y0 = h * b / bands, y1 = h * (b + 1) / bands;
    const std::size_t from = std::size_t(y0) * w * 3, to = std::size_t(y1) * w * 3;
    Frame& bf = bandFrames_[std::size_t(b)];
    bf.width = w, bf.height = y1 - y0;
    bf.rgb.assign(f.rgb.begin() + std::ptrdiff_t(from), f.rgb.begin() + std::ptrdiff_t(to));
    toneMapToSrgb8(bf, ev, tm, bandRgb8_[std::size_t(b)]);
    std::copy(bandRgb8_[std::size_t(b)].begin(), bandRgb8_[std::size_t(b)].end(),
              out.begin() + std::ptrdiff_t(from));
  });
}

}  // namespace occ::viewer
