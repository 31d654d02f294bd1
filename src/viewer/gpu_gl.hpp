// OpenGL for the viewer's GPU code (gpu_display, gpu_renderer): the headers, the one error type
// and the shader helpers. A GpuError's message is one line saying why; the window answers it by
// falling back to the CPU path.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <stdexcept>
#include <string>

namespace occ::viewer {

struct GpuError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A linked program of a vertex and a fragment shader; throws GpuError with the driver's first
// log line (`what` names the program) when either does not compile or they do not link.
GLuint linkProgram(const char* what, const char* vertex, const char* fragment);

// The full-screen triangle's vertex shader (gl_VertexID, no buffers): uv runs 0..1 across the
// screen, v = 0 at the top (a frame's first row is the top of the picture).
extern const char* const kFullScreenVertex;

// True on Mesa's software rasterisers (llvmpipe, softpipe) and other CPU renderers, where the
// CPU ray caster is the faster path.
bool softwareRenderer();

// "llvmpipe (LLVM 15.0.6, 256 bits)": GL_RENDERER.
std::string rendererName();

// A hidden window's OpenGL 3.3 core context, current while it lives: for the GPU code's tests
// (tests/viewer/gpu_gl_check.cpp), which may not touch GLFW themselves. Throws GpuError when
// there is no display or no such context.
class HiddenGlContext {
 public:
  HiddenGlContext();
  ~HiddenGlContext();
  HiddenGlContext(const HiddenGlContext&) = delete;
  HiddenGlContext& operator=(const HiddenGlContext&) = delete;

 private:
  void* window_ = nullptr;
};

}  // namespace occ::viewer
