#include "engine/maps/cube_input.hpp"

#include "engine/io/image.hpp"
#include "engine/io/path.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace occ {

namespace {

// sRGB's decoding curve (the one loadPanoramaOrMap applies).
float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace

const char* cubeFaceName(CubeFace f) {
  static const char* names[] = {"front", "right", "back", "left", "up", "down"};
  return names[int(f)];
}

Vec3d cubeFaceDirection(CubeFace face, double s, double t) {
  Vec3d d;
  switch (face) {
    case CubeFace::Front:
      d = {s, -t, -1.0};
      break;
    case CubeFace::Right:
      d = {1.0, -t, s};
      break;
    case CubeFace::Back:
      d = {-s, -t, 1.0};
      break;
    case CubeFace::Left:
      d = {-1.0, -t, -s};
      break;
    case CubeFace::Up:
      d = {s, 1.0, -t};
      break;
    case CubeFace::Down:
    default:
      d = {s, -1.0, t};
      break;
  }
  return glm::normalize(d);
}

CubeFacePoint cubeFacePoint(const Vec3d& d) {
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  if (az >= ax && az >= ay) {
    if (d.z < 0.0) return {CubeFace::Front, d.x / az, -d.y / az};
    return {CubeFace::Back, -d.x / az, -d.y / az};
  }
  if (ax >= ay) {
    if (d.x > 0.0) return {CubeFace::Right, d.z / ax, -d.y / ax};
    return {CubeFace::Left, -d.z / ax, -d.y / ax};
  }
  if (d.y > 0.0) return {CubeFace::Up, d.x / ay, -d.z / ay};
  return {CubeFace::Down, d.x / ay, d.z / ay};
}

RgbImage readRgbImage(const std::string& path, bool decodeSrgb, std::int64_t maxBytes) {
  requireReadableFile(path);
  ImageReader in(path);
  const ImageInfo& spec = in.info();
  const std::int64_t W = spec.width, H = spec.height;
  const int nch = spec.channels;
  if (W <= 0 || H <= 0 || nch <= 0) throw MapError(path + ": zero-size image");
  if (W * H * std::max(nch, 3) * std::int64_t(sizeof(float)) > maxBytes)
    throw MapError(path + ": " + std::to_string(W) + " x " + std::to_string(H) +
                   " image is larger than the memory budget of " + std::to_string(maxBytes >> 20) +
                   " MiB");
  const int readCh = std::min(nch, 3);
  std::vector<float> pix(std::size_t(W * H * readCh));
  in.read(readCh, pix.data());

  RgbImage img;
  img.width = int(W);
  img.height = int(H);
  img.integer = spec.integer;
  img.bits = spec.bits;
  const bool linearise = decodeSrgb && img.integer && !spec.linear;
  float lut[256];
  for (int k = 0; k < 256; ++k) lut[k] = srgbToLinear(float(k) / 255.0f);
  const bool eightBit = spec.uint8;
  img.rgb.resize(std::size_t(W * H * 3));
  // The decoding chosen once, not per pixel.
  auto expand = [&](auto decode) {
    tbb::parallel_for(std::int64_t(0), H, [&](std::int64_t y) {
      const float* p = pix.data() + y * W * readCh;
      float* o = img.rgb.data() + y * W * 3;
      if (readCh == 3) {
        for (std::int64_t k = 0; k < W * 3; ++k) o[k] = decode(p[k]);
      } else {
        for (std::int64_t x = 0; x < W; ++x)
          o[3 * x] = o[3 * x + 1] = o[3 * x + 2] = decode(p[x * readCh]);
      }
    });
  };
  if (!linearise)
    expand([](float v) { return v; });
  else if (eightBit)
    expand([&lut](float v) { return lut[std::clamp(int(std::lround(v * 255.0f)), 0, 255)]; });
  else
    expand(srgbToLinear);
  return img;
}

std::pair<int, int> imageDimensions(const std::string& path) {
  const ImageReader in(path);
  return {in.info().width, in.info().height};
}

EnvMap cubeFromFaces(const std::array<const RgbImage*, kCubeFaceCount>& faces) {
  int size = 0, first = -1;
  for (int f = 0; f < kCubeFaceCount; ++f) {
    const RgbImage* img = faces[f];
    if (!img) continue;
    const std::string name = cubeFaceName(CubeFace(f));
    if (img->width != img->height)
      throw MapError(name + " face: " + std::to_string(img->width) + " x " +
                     std::to_string(img->height) + " is not square");
    if (first < 0) {
      size = img->width, first = f;
    } else if (img->width != size) {
      throw MapError(name + " face: " + std::to_string(img->width) + " x " +
                     std::to_string(img->height) + " differs from the " +
                     cubeFaceName(CubeFace(first)) + " face's " + std::to_string(size) + " x " +
                     std::to_string(size));
    }
  }
  if (first < 0) throw MapError("cube: no face given");
  // N = round(2 / delta) = size: every texel of the layout is a texel of a face.
  const Layout layout = Layout::fromDelta(LayoutKind::Cube, 2.0 / size, 0);
  if (layout.height() != size)
    throw MapError("cube: a face of " + std::to_string(size) + " texels");
  EnvMap m = allocateEnvMap(layout, Fill::Zero);
  // Each of the layout's six squares (guard 0) is one face seen another way round: which face,
  // from its centre, and a missing one stays black.
  tbb::parallel_for(0, kCubeFaceCount * size, [&](int row) {
    const int square = row / size, j = row % size;
    const RgbImage* img =
        faces[int(cubeFacePoint(layout.direction((square + 0.5) * size, 0.5 * size)).face)];
    if (!img) return;
    for (int i = square * size; i < (square + 1) * size; ++i) {
      const CubeFacePoint p = cubeFacePoint(layout.texelDirection(i, j));
      // A texel centre maps to a texel centre (a signed permutation of the face coordinates).
      const int x = std::clamp(int(std::lround((p.s + 1.0) * 0.5 * size - 0.5)), 0, size - 1);
      const int y = std::clamp(int(std::lround((p.t + 1.0) * 0.5 * size - 0.5)), 0, size - 1);
      const float* src = img->rgb.data() + (std::size_t(y) * size + x) * 3;
      float* dst = m.texel(i, j);
      dst[0] = src[0], dst[1] = src[1], dst[2] = src[2];
    }
  });
  return m;
}

EnvMap loadCubeFaces(const std::array<std::string, kCubeFaceCount>& paths, std::int64_t maxBytes,
                     const ProgressFn& progress) {
  std::array<RgbImage, kCubeFaceCount> images;
  std::array<const RgbImage*, kCubeFaceCount> faces{};
  std::string source = "cube:";
  std::int64_t bytes = 0;
  for (int f = 0; f < kCubeFaceCount; ++f) {
    source += f ? ", " : " ";
    if (paths[f].empty()) {
      source += "-";
      continue;
    }
    images[f] = readRgbImage(paths[f], true, maxBytes - bytes);
    bytes += std::int64_t(images[f].rgb.size() * sizeof(float));
    faces[f] = &images[f];
    source += std::filesystem::path(paths[f]).filename().string();
    if (progress) progress(double(f + 1) / kCubeFaceCount);
  }
  EnvMap m;
  try {
    m = cubeFromFaces(faces);
  } catch (const MapError& e) {
    // Name the file of the face that does not fit.
    std::string msg = e.what();
    for (int f = 0; f < kCubeFaceCount; ++f)
      if (msg.rfind(std::string(cubeFaceName(CubeFace(f))) + " face", 0) == 0)
        throw MapError(paths[f] + ": " + msg);
    throw;
  }
  m.meta.source = source;
  m.meta.pixelType = PixelType::Half;
  for (const RgbImage& img : images)
    if (!img.rgb.empty() && !img.integer) m.meta.pixelType = PixelType::Float;
  return m;
}

}  // namespace occ
