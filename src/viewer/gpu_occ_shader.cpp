// The GPU renderer's fragment shader (gpu_renderer.hpp): the ray caster of engine/render in
// GLSL, one fragment a pixel. Each function is the transcription of its CPU counterpart, in float
// as the CPU's hot loop runs: the layouts' toPixel (engine/render/simd_mapping.hpp, exact math),
// the taps' coordinates and the modes' combination (engine/render/sampling.hpp: tapCoords,
// combine), supersampling and pixel duplication (engine/render/raycaster.cpp: renderBand), the
// fall back of a ray whose tile is not resident to the finest coarser level that is (slowSample).
// Texels are read from the tile atlas (gpu_atlas.hpp) with texelFetch, never filtered by the GPU,
// so every mode is the CPU's arithmetic.
#include "src/viewer/gpu_renderer.hpp"

namespace occ::viewer {

// After "#version 330 core" and the variant's defines (gpu_renderer.cpp, programFor): KIND,
// VARIANT, SAMPLING, DUP, BORDER and MAX_LEVELS are compile-time constants, so each variant's
// shader is only its own mapping and mode (as the CPU's per-frame dispatch), and no renderer pays
// for the others.
const char* const kOccFragment = R"(
out vec4 color;
uniform sampler2D atlas;  // the tiles, RGBA32F, each in a slot of its texels and BORDER around
uniform isampler2D pages; // the map's page table: tile key k at (k % 1024, k / 1024), slot or -1
uniform int level;        // the level the frame asks for
uniform int levels;       // the map's levels (the last always resident)
uniform ivec2 sizes[MAX_LEVELS];  // per level: width and height
uniform vec4 p0[MAX_LEVELS];      // per level: the layout's constants (layoutUniforms)
uniform float p1[MAX_LEVELS];
uniform int first[MAX_LEVELS];    // per level: the key of its tile 0
uniform int tilesX[MAX_LEVELS];   // per level: tiles a row
uniform ivec4 tile;       // log2 of the tile side, the slot side, slots an atlas row
const int kind = KIND;        // 0 cross / cross-ea, 1 clover / octahedral, 2 latlong, 3 cube
const int variant = VARIANT;  // cross: equal-area; clover: octahedral
const int sampling = SAMPLING;  // 0 point, 1 U, 2 V, 3 bilinear, 4 bicubic
const int dup = DUP;            // pixel duplication: one key ray per 2 x 2 block
uniform int nss;          // samples a pixel
uniform vec2 offsets[64]; // their sub-pixel offsets
uniform vec3 fwd, rgt, up;
uniform vec4 view;        // sx, ex, sy, ey (raycaster.cpp: View)
uniform float scale;      // layer weight times the node's exposure

const float kPi = 3.14159265358979;
const float kHalfPi = 1.57079632679490;
const float kTwoPi = 6.28318530717959;

// atan2 with std::atan2's value where GLSL's atan leaves it undefined (both zero).
float atan2(float y, float x) {
  if (x == 0.0 && y == 0.0) return 0.0;
  return atan(y, x);
}
float sinXOverX(float x) {
  float x2 = x * x;
  return x2 < 1e-3 ? 1.0 - x2 * (1.0 / 6.0) : sin(x) / x;
}

vec2 crossPixel(vec3 d, vec4 p0, float p1) {
  bool xz = abs(d.z) >= abs(d.y);
  float side = xz ? d.z : d.y, axis = xz ? d.y : d.z;
  float rr = d.x * d.x + side * side;
  float h;
  if (variant == 1)
    h = axis * (1.0 / sqrt(rr + axis * axis));
  else
    h = rr > 0.0 ? axis * (1.0 / sqrt(rr)) : 0.0;
  float theta = atan2(side, d.x);
  if (theta < 0.0) theta += kTwoPi;
  // p0 = (G, W / 2pi, block height, hMax), p1 = H / (2 hMax)
  return vec2(p0.x + theta * p0.y, (xz ? 0.0 : p0.z) + p0.x + (p0.w - h) * p1);
}

vec2 cloverPixel(vec3 d, vec4 p0) {
  bool plusX = !(d.x < 0.0);
  float xp = abs(d.x);
  bool xz = abs(d.z) >= abs(d.y);
  float num = xz ? d.z : d.y, hgt = xz ? d.y : d.z;
  float rr = xp * xp + num * num;
  float ang = atan2(num, xp);
  float h = rr > 0.0 ? hgt * (1.0 / sqrt(rr)) : 0.0;
  if (variant == 1) h = h / sinXOverX(ang);
  float a = xz ? ang : h, b = xz ? h : ang;
  // p0 = (N + 2G, G, N / pi)
  return vec2((plusX ? 0.0 : p0.x) + p0.y + (a + kHalfPi) * p0.z, p0.y + (kHalfPi - b) * p0.z);
}

vec2 latlongPixel(vec3 d, vec4 p0) {
  float lambda = atan2(d.x, -d.z);  // 0 at the poles, as the CPU's SIMD path
  float phi = atan2(d.y, sqrt(d.x * d.x + d.z * d.z));
  // p0 = (G, W, H)
  return vec2(p0.x + (lambda * (1.0 / kTwoPi) + 0.5) * p0.y,
              p0.x + (0.5 - phi * (1.0 / kPi)) * p0.z);
}

vec2 cubePixel(vec3 d, vec4 p0) {
  float ax = abs(d.x), ay = abs(d.y), az = abs(d.z);
  bool xMajor = ax >= ay && ax >= az, yMajor = !xMajor && ay >= az;
  float face = xMajor ? (d.x >= 0.0 ? 0.0 : 1.0)
                      : yMajor ? (d.y >= 0.0 ? 2.0 : 3.0) : (d.z >= 0.0 ? 4.0 : 5.0);
  float ma = xMajor ? ax : yMajor ? ay : az;
  float sc = xMajor ? (d.x >= 0.0 ? -d.z : d.z) : yMajor ? d.x : (d.z >= 0.0 ? d.x : -d.x);
  float tc = yMajor ? (d.y >= 0.0 ? d.z : -d.z) : -d.y;
  float inv = ma > 0.0 ? 1.0 / ma : 0.0;
  // p0 = (N + 2G, G, N / 2)
  return vec2(face * p0.x + p0.y + (sc * inv + 1.0) * p0.z, p0.y + (tc * inv + 1.0) * p0.z);
}

vec2 toPixel(vec3 d, int l) {
  if (kind == 0) return crossPixel(d, p0[l], p1[l]);
  if (kind == 1) return cloverPixel(d, p0[l]);
  if (kind == 2) return latlongPixel(d, p0[l]);
  return cubePixel(d, p0[l]);
}

// NaN-safe clamp (a NaN lands on the lower bound), as sampling.hpp's clampf.
float clampf(float x, float lo, float hi) {
  x = x > lo ? x : lo;
  return x < hi ? x : hi;
}
ivec2 origin;  // atlas texel of the sampled level's texel (0, 0), through the sampled tile's slot
vec3 tap(int i, int j) { return texelFetch(atlas, origin + ivec2(i, j), 0).rgb; }
void catmullRom(float t, out vec4 w) {
  float t2 = t * t, t3 = t2 * t;
  w = 0.5 * vec4(-t3 + 2.0 * t2 - t, 3.0 * t3 - 5.0 * t2 + 2.0, -3.0 * t3 + 4.0 * t2 + t, t3 - t2);
}

// tapCoords and combine of sampling.hpp at level l; false when the footprint's tile is not in the
// atlas (its border holds the neighbours' texels: a footprint lies in its first tap's slot).
bool sampleAt(vec2 p, int l, out vec3 c) {
  ivec2 size = sizes[l];
  bool linX = sampling == 1 || sampling >= 3, linY = sampling == 2 || sampling >= 3;
  int lo = sampling == 4 ? 1 : 0;
  int hiX = sampling == 4 ? 2 : linX ? 1 : 0, hiY = sampling == 4 ? 2 : linY ? 1 : 0;
  float x = clampf(linX ? p.x - 0.5 : p.x, float(lo), float(size.x - 1 - lo));
  float y = clampf(linY ? p.y - 0.5 : p.y, float(lo), float(size.y - 1 - lo));
  int i = int(x), j = int(y);
  float fx = 0.0, fy = 0.0;
  if (linX) i = min(i, size.x - 1 - hiX), fx = x - float(i);
  if (linY) j = min(j, size.y - 1 - hiY), fy = y - float(j);
  int tx = i >> tile.x, ty = j >> tile.x, key = first[l] + ty * tilesX[l] + tx;
  int slot = texelFetch(pages, ivec2(key & 1023, key >> 10), 0).r;
  if (slot < 0) return false;
  origin = ivec2((slot % tile.z) * tile.y + BORDER - (tx << tile.x),
                 (slot / tile.z) * tile.y + BORDER - (ty << tile.x));
  if (sampling == 0) {
    c = tap(i, j);
    return true;
  }
  if (sampling == 1) {
    c = tap(i, j) * (1.0 - fx) + tap(i + 1, j) * fx;
    return true;
  }
  if (sampling == 2) {
    c = tap(i, j) * (1.0 - fy) + tap(i, j + 1) * fy;
    return true;
  }
  if (sampling == 3) {
    vec3 a = tap(i, j), b = tap(i + 1, j), e = tap(i, j + 1), d = tap(i + 1, j + 1);
    vec3 top = a + fx * (b - a), bot = e + fx * (d - e);
    c = top + fy * (bot - top);
    return true;
  }
  vec4 wx, wy;
  catmullRom(fx, wx);
  catmullRom(fy, wy);
  vec3 acc = vec3(0.0);
  for (int b = 0; b < 4; ++b) {
    vec3 row = tap(i - 1, j - 1 + b) * wx.x + tap(i, j - 1 + b) * wx.y +
               tap(i + 1, j - 1 + b) * wx.z + tap(i + 2, j - 1 + b) * wx.w;
    acc += row * wy[b];
  }
  c = max(acc, vec3(0.0));
  return true;
}

// A ray at the frame's level, or at the finest coarser level whose tile is in the atlas.
vec3 sampleRay(vec3 d) {
  vec3 c = vec3(0.0);
  for (int l = level; l < levels; ++l)
    if (sampleAt(toPixel(d, l), l, c)) return c;
  return c;  // not reached: the coarsest level is in the atlas
}

void main() {
  // The target's first row is the top of the picture (as a Frame's): pixel (x, y) from the top.
  int x = int(gl_FragCoord.x), y = int(gl_FragCoord.y);
  float step = 1.0;
  if (dup == 1) x = x - x % 2, y = y - y % 2, step = 2.0;
  vec3 acc = vec3(0.0);
  for (int s = 0; s < nss; ++s) {
    float px = float(x) + step * offsets[s].x, py = float(y) + step * offsets[s].y;
    float a = px * view.x - view.y, b = view.w - py * view.z;
    vec3 d = (fwd + up * b) + rgt * a;
    acc += sampleRay(d);
  }
  if (nss > 1) acc *= 1.0 / float(nss);
  color = vec4(acc * scale, 1.0);
}
)";

}  // namespace occ::viewer
