// The tone-mapping display pass (gpu_display.hpp).
#include "src/viewer/gpu_display.hpp"

#include <cmath>
#include <string>

namespace occ::viewer {

namespace {

// toneMapValue (engine/render/tonemap.cpp) in its branch-free form: NaN (tested on the bits, so
// no compiler's fast math can drop the test) and negatives give 0; Inf goes through the bounds.
// Then toneMapToSrgb8's own table (occ::srgb8Table, 256 x 256 R8): the code the CPU would write,
// which the 8-bit framebuffer stores back exactly; a look-up instead of three pow a pixel.
// After "#version 330 core" and "#define CURVE n": one program a curve (no branch on it).
const char* kToneMapFragment = R"(
in vec2 uv;
out vec4 color;
uniform sampler2D frame;
uniform sampler2D table;
uniform float scale;  // 2^EV
const int curve = CURVE;  // 0 clamp, 1 Reinhard, 2 filmic
bool isNan(float x) {
  uint b = floatBitsToUint(x);
  return (b & 0x7f800000u) == 0x7f800000u && (b & 0x007fffffu) != 0u;
}
float tone(float v) {
  float x = v * scale;
  if (isNan(x) || !(x > 0.0)) return 0.0;
  if (curve == 0) return min(x, 1.0);
  if (curve == 1) {
    x = min(x, 3.402823466e38);
    return x / (1.0 + x);
  }
  x = min(x, 1e6);
  return min(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 1.0);
}
float srgb(float y) {
  int i = int(y * 65535.0 + 0.5);
  return texelFetch(table, ivec2(i & 255, i >> 8), 0).r;
}
void main() {
  // Texel for texel: the frame's first row is the top of the picture, the window's first row its
  // bottom.
  ivec2 size = textureSize(frame, 0);
  vec3 v = texelFetch(frame, ivec2(int(gl_FragCoord.x), size.y - 1 - int(gl_FragCoord.y)), 0).rgb;
  color = vec4(srgb(tone(v.r)), srgb(tone(v.g)), srgb(tone(v.b)), 1.0);
}
)";

void nearest(GLuint texture) {
  glBindTexture(GL_TEXTURE_2D, texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

}  // namespace

GpuDisplay::GpuDisplay() {
  for (int c = 0; c < 3; ++c) {
    const std::string src =
        "#version 330 core\n#define CURVE " + std::to_string(c) + "\n" + kToneMapFragment;
    Curve& p = curves_[c];
    p.program = linkProgram("tone-map", kFullScreenVertex, src.c_str());
    p.frame = glGetUniformLocation(p.program, "frame");
    p.table = glGetUniformLocation(p.program, "table");
    p.scale = glGetUniformLocation(p.program, "scale");
  }
  glGenVertexArrays(1, &vao_);
  glGenTextures(1, &texture_);
  nearest(texture_);
  glGenTextures(1, &table_);
  nearest(table_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, 256, kSrgb8TableSize / 256, 0, GL_RED, GL_UNSIGNED_BYTE,
               srgb8Table().data());
}

GpuDisplay::~GpuDisplay() {
  glDeleteTextures(1, &texture_);
  glDeleteTextures(1, &table_);
  glDeleteVertexArrays(1, &vao_);
  for (const Curve& c : curves_) glDeleteProgram(c.program);
}

void GpuDisplay::upload(const Frame& f) {
  if (f.width <= 0 || f.height <= 0 || f.rgb.size() < std::size_t(f.width) * f.height * 3) return;
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (f.width != w_ || f.height != h_) {
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, f.width, f.height, 0, GL_RGB, GL_FLOAT, f.rgb.data());
    w_ = f.width, h_ = f.height;
  } else {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w_, h_, GL_RGB, GL_FLOAT, f.rgb.data());
  }
}

void GpuDisplay::draw(GLuint texture, double exposureEv, ToneMap toneMap) const {
  const Curve& c = curves_[toneMap == ToneMap::Clamp ? 0 : toneMap == ToneMap::Reinhard ? 1 : 2];
  glUseProgram(c.program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture);
  glUniform1i(c.frame, 0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, table_);
  glUniform1i(c.table, 1);
  glActiveTexture(GL_TEXTURE0);
  glUniform1f(c.scale, float(std::exp2(exposureEv)));
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace occ::viewer
