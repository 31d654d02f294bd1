// The last step of the window's pipeline on the GPU: a linear HDR frame (RGB32F texture, first
// row the top of the picture) drawn texel for texel with exposure, the tone curve and the sRGB
// encoding in the fragment shader: the curves of occ::toneMapToSrgb8 (engine/render/tonemap.hpp),
// within one 8-bit code value (tests/viewer/gpu_gl_check.cpp). Used by both renderers: the CPU
// caster's frame is uploaded as it is cast, the GPU renderer's is already a texture.
#pragma once

#include "src/viewer/gpu_gl.hpp"

#include "engine/render/raycaster.hpp"
#include "engine/render/tonemap.hpp"

namespace occ::viewer {

class GpuDisplay {
 public:
  GpuDisplay();  // throws GpuError when the shader does not compile
  ~GpuDisplay();
  GpuDisplay(const GpuDisplay&) = delete;
  GpuDisplay& operator=(const GpuDisplay&) = delete;

  // The frame as the texture to show (RGB32F: every float reaches the shader as it is, 1e6, Inf
  // and NaN included); reallocated only when the size changes.
  void upload(const Frame& frame);
  GLuint texture() const { return texture_; }
  int width() const { return w_; }
  int height() const { return h_; }

  // Draws `texture` over the current viewport: value times 2^exposureEv, then the curve and
  // toneMapToSrgb8's table (occ::srgb8Table).
  void draw(GLuint texture, double exposureEv, ToneMap toneMap) const;

 private:
  struct Curve {
    GLuint program = 0;
    GLint frame = -1, table = -1, scale = -1;
  };
  Curve curves_[3];  // clamp, Reinhard, filmic
  GLuint vao_ = 0, texture_ = 0, table_ = 0;
  int w_ = 0, h_ = 0;
};

}  // namespace occ::viewer
