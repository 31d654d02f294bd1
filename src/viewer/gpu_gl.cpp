// The viewer's shader helpers (gpu_gl.hpp).
#include "src/viewer/gpu_gl.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cctype>

namespace occ::viewer {

namespace {

std::string firstLine(std::string log) {
  const std::size_t nl = log.find('\n');
  if (nl != std::string::npos) log.resize(nl);
  return log.empty() ? std::string("no log") : log;
}

GLuint compile(const char* what, GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw GpuError(std::string(what) + " shader does not compile: " + firstLine(log));
  }
  return s;
}

}  // namespace

const char* const kFullScreenVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);  // (0,0) (2,0) (0,2)
  uv = vec2(p.x, 1.0 - p.y);
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

GLuint linkProgram(const char* what, const char* vertex, const char* fragment) {
  const GLuint vs = compile(what, GL_VERTEX_SHADER, vertex);
  GLuint fs = 0;
  try {
    fs = compile(what, GL_FRAGMENT_SHADER, fragment);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    throw GpuError(std::string(what) + " program does not link: " + firstLine(log));
  }
  return p;
}

std::string rendererName() {
  const GLubyte* r = glGetString(GL_RENDERER);
  return r ? reinterpret_cast<const char*>(r) : "unknown";
}

bool softwareRenderer() {
  std::string r = rendererName();
  std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* sw : {"llvmpipe", "softpipe", "software", "swrast", "swr"})
    if (r.find(sw) != std::string::npos) return true;
  return false;
}

HiddenGlContext::HiddenGlContext() {
  if (!glfwInit()) throw GpuError("no display for an OpenGL context");
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* w = glfwCreateWindow(64, 64, "occ", nullptr, nullptr);
  if (!w) {
    glfwTerminate();
    throw GpuError("no OpenGL 3.3 core context");
  }
  glfwMakeContextCurrent(w);
  window_ = w;
}

HiddenGlContext::~HiddenGlContext() {
  glfwDestroyWindow(static_cast<GLFWwindow*>(window_));
  glfwTerminate();
}

}  // namespace occ::viewer
