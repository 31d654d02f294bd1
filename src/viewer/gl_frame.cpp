// The viewer's GL frame: one full-screen triangle showing the frame as a texture, texel for texel,
// tone-mapped by the display shader (gpu_display.hpp); the upload of a CPU-cast frame; reading
// the picture back for screenshots.
#include "src/viewer/viewer.hpp"

#include "engine/io/image.hpp"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <iostream>

namespace occ::viewer {

namespace {

// Without the tone-mapping shader (it did not compile): the frame tone-mapped on the CPU by
// occ::toneMapToSrgb8 and drawn from an 8-bit texture, texel for texel.
const char* kPlainFragment = R"(#version 330 core
in vec2 uv;
out vec4 color;
uniform sampler2D frame;
void main() { color = vec4(texture(frame, uv).rgb, 1.0); }
)";

}  // namespace

void Viewer::initGl() {
  try {
    display_ = std::make_unique<GpuDisplay>();
  } catch (const GpuError& e) {
    std::cerr << "occ view: " << e.what() << ": tone mapping on the CPU\n";
    program_ = linkProgram("plain", kFullScreenVertex, kPlainFragment);
    glGenVertexArrays(1, &vao_);
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  initRenderer();
}

void Viewer::deleteGl() {
  gpu_.reset();
  display_.reset();
  if (program_) {
    glDeleteTextures(1, &texture_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteProgram(program_);
  }
}

// The cast frame to the GPU: the linear frame itself (RGB32F; exposure and the tone curve are the
// display shader's, so a new exposure uploads nothing), or without that shader the CPU's 8-bit
// tone map. The GPU renderer's frame is a texture already.
void Viewer::upload() {
  if (display_) {
    if (frameDirty_) {
      const double t0 = now();
      display_->upload(frame_);
      lastToneOnlyMs_ = 0.0;
      lastToneMs_ = (now() - t0) * 1e3;
      frameDirty_ = false;
    } else if (shownGpu_) {
      lastToneOnlyMs_ = lastToneMs_ = 0.0;
    }
    shownExposure_ = input_.quality().exposureEv;
    return;
  }
  if (frameDirty_ || shownExposure_ != input_.quality().exposureEv) {
    const double t0 = now();
    toneMapToSrgb8(frame_, input_.quality().exposureEv, input_.quality().toneMap, rgb8_);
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
  if (display_) {
    if (shownGpu_ || display_->width() > 0)
      display_->draw(shownGpu_ ? gpu_->texture() : display_->texture(), input_.quality().exposureEv,
                     input_.quality().toneMap);
  } else if (texW_ > 0) {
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
    drawRendererNote();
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

}  // namespace occ::viewer
