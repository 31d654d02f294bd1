// Image input (convert.hpp: loadPanoramaOrMap): an OCC map, or any image engine/io reads taken as
// an equirectangular panorama, full or partial.
#include "engine/maps/convert.hpp"

#include "engine/diag/format.hpp"
#include "engine/io/image.hpp"
#include "engine/io/path.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

namespace occ {

namespace {

// sRGB transfer function, decoded.
float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

std::string fmt(double v) {
  return formatNumber(v, 4);
}

}  // namespace

EnvMap loadPanoramaOrMap(const std::string& path, const PanoramaOptions& opt,
                         const ProgressFn& progress) {
  requireReadableFile(path);
  const bool partial = opt.hfovDeg || opt.vfovDeg;
  std::optional<MapHeader> header;
  try {
    header = readMapHeader(path);  // an OCC map, or a plain 2:1 OpenEXR panorama
  } catch (const std::exception&) {
    // Any other image (or a broken EXR, whose error the image reader gives).
  }
  if (header && header->isOccMap) {
    if (partial)
      throw MapError(path +
                     ": an OCC map covers the whole sphere; --hfov/--vfov apply to panoramas only");
    return readMap(path, opt.maxBytes, progress);
  }
  if (header && !partial) {
    // Read by OpenEXR itself, which decodes the file's chunks on every core.
    EnvMap img = readMap(path, opt.maxBytes, progress);
    img.meta.source = std::filesystem::path(path).filename().string();
    img.meta.pixelType = PixelType::Float;  // as any floating-point input (below)
    return img;
  }

  ImageReader in(path);
  const ImageInfo& spec = in.info();
  const std::int64_t W = spec.width, H = spec.height;
  const int nch = spec.channels;
  if (W <= 0 || H <= 0 || nch <= 0) throw MapError(path + ": zero-size image");
  const std::int64_t bytes = W * H * std::max(nch, 3) * std::int64_t(sizeof(float));
  if (bytes > opt.maxBytes)
    throw MapError(path + ": " + std::to_string(W) + " x " + std::to_string(H) + " image needs " +
                   std::to_string(bytes >> 20) + " MiB, more than the budget of " +
                   std::to_string(opt.maxBytes >> 20) + " MiB");
  // Full panoramas are read straight into the map's image when the file has 3 or more channels
  // (the first three; alpha dropped); greyscale and partial ones go through `pix`.
  const int readCh = std::min(nch, 3);
  if (!partial && W != 2 * H)
    throw MapError(path + ": image is " + std::to_string(W) + " x " + std::to_string(H) +
                   ", not a 2:1 equirectangular panorama (give --hfov/--vfov for a partial one)");
  const bool direct = !partial && readCh == 3;
  EnvMap img;
  std::vector<float> pix;
  try {
    if (direct) {
      img.layout = Layout::fromWidth(LayoutKind::LatLong, int(W), 0);
      resizeZeroed(img.rgb, std::size_t(W * H * 3), Fill::None);  // read_image writes every value
    } else {
      pix.resize(std::size_t(W * H * readCh));
    }
  } catch (const std::bad_alloc&) {
    throw MapError(path + ": out of memory for a " + std::to_string(W) + " x " + std::to_string(H) +
                   " image");
  }
  in.read(readCh, direct ? img.rgb.data() : pix.data(), progress);

  // Integer formats hold sRGB-encoded values unless the file says linear; floats are linear.
  const bool integer = spec.integer;
  const bool linearise = integer && !spec.linear;
  std::vector<float> lut;
  if (linearise && spec.uint8) {
    lut.resize(256);
    for (int k = 0; k < 256; ++k) lut[k] = srgbToLinear(k / 255.0f);
  }
  auto decode = [&](float v) {
    if (!linearise) return v;
    if (!lut.empty()) return lut[std::size_t(std::clamp(std::lround(v * 255.0f), 0L, 255L))];
    return srgbToLinear(v);
  };

  img.meta.source = std::filesystem::path(path).filename().string();
  img.meta.pixelType = integer ? PixelType::Half : PixelType::Float;
  auto rgbAt = [&](std::int64_t x, std::int64_t y, float* o) {
    const float* p = pix.data() + (y * W + x) * readCh;
    for (int c = 0; c < 3; ++c) o[c] = decode(p[readCh == 3 ? c : 0]);
  };

  if (!partial) {
    if (direct) {
      if (linearise)
        tbb::parallel_for(std::int64_t(0), H, [&](std::int64_t y) {
          float* row = img.rgb.data() + y * W * 3;
          for (std::int64_t k = 0; k < W * 3; ++k) row[k] = decode(row[k]);
        });
      return img;
    }
    img.layout = Layout::fromWidth(LayoutKind::LatLong, int(W), 0);
    resizeZeroed(img.rgb, std::size_t(W * H * 3), Fill::None);  // every texel written below
    tbb::parallel_for(std::int64_t(0), H, [&](std::int64_t y) {
      for (std::int64_t x = 0; x < W; ++x) rgbAt(x, y, img.rgb.data() + (y * W + x) * 3);
    });
    return img;
  }

  // A partial equirectangular panorama of hfov x vfov, centred on (centreYaw, centrePitch):
  // placed into a full latlong map of the same angular resolution (horizontally), the rest
  // black. Its rows are latitudes, its columns longitudes (GPano's full canvas is equirectangular),
  // so the covered region is a latlong box; a box beyond a pole covers nothing there.
  double hfov = opt.hfovDeg.value_or(0), vfov = opt.vfovDeg.value_or(0);
  if (!opt.hfovDeg) hfov = vfov * double(W) / double(H);
  if (!opt.vfovDeg) vfov = hfov * double(H) / double(W);
  if (!(hfov > 0 && hfov <= 360.0))
    throw MapError(path + ": horizontal field of view " + fmt(hfov) +
                   " is not in (0, 360] degrees");
  if (!(vfov > 0 && vfov <= 180.0))
    throw MapError(path + ": vertical field of view " + fmt(vfov) + " is not in (0, 180] degrees");
  const std::int64_t fullW = std::max<std::int64_t>(2, 2 * std::llround(double(W) * 180.0 / hfov));
  if (fullW * (fullW / 2) * 12 > opt.maxBytes || fullW > 1'000'000)
    throw MapError(path + ": a " + fmt(hfov) + " degree wide image of " + std::to_string(W) +
                   " texels makes a full panorama too large for the memory budget");
  img.layout = Layout::fromWidth(LayoutKind::LatLong, int(fullW), 0);
  resizeZeroed(img.rgb, std::size_t(img.layout.texelCount()) * 3);
  if (!std::isfinite(opt.centreYawDeg) || !(std::abs(opt.centrePitchDeg) <= 90.0))
    throw MapError(path + ": a partial panorama's centre (" + fmt(opt.centreYawDeg) + ", " +
                   fmt(opt.centrePitchDeg) + ") is not a direction");
  const double hf = degToRad(hfov), vf = degToRad(vfov);
  const double cy = degToRad(opt.centreYawDeg), cp = degToRad(opt.centrePitchDeg);
  MapMetadata::Covered covered;
  covered.yawFrom = opt.centreYawDeg - 0.5 * hfov, covered.yawTo = opt.centreYawDeg + 0.5 * hfov;
  if (hfov < 360.0)
    covered.yawFrom = wrapDegrees(covered.yawFrom), covered.yawTo = wrapDegrees(covered.yawTo);
  covered.pitchFrom = std::max(-90.0, opt.centrePitchDeg - 0.5 * vfov);
  covered.pitchTo = std::min(90.0, opt.centrePitchDeg + 0.5 * vfov);
  img.meta.covered = covered;
  const int fw = img.layout.width(), fh = img.layout.height();
  tbb::parallel_for(0, fh, [&](int j) {
    for (int i = 0; i < fw; ++i) {
      const Vec2d ll0 = toLatLong(img.layout.texelDirection(i, j));
      // Relative to the centre: longitude wrapped to (-pi, pi], latitude shifted.
      Vec2d ll(ll0.x - cy, ll0.y - cp);
      if (ll.x > kPi) ll.x -= kTwoPi;
      if (ll.x <= -kPi) ll.x += kTwoPi;
      if (std::abs(ll.x) > 0.5 * hf || std::abs(ll.y) > 0.5 * vf) continue;
      // The partial image is equirectangular over [-hf/2, hf/2] x [-vf/2, vf/2] around it.
      const double u = (ll.x / hf + 0.5) * double(W) - 0.5, v = (0.5 - ll.y / vf) * double(H) - 0.5;
      const std::int64_t x0 = std::clamp<std::int64_t>(std::int64_t(std::floor(u)), 0, W - 1);
      const std::int64_t y0 = std::clamp<std::int64_t>(std::int64_t(std::floor(v)), 0, H - 1);
      const std::int64_t x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
      const float fx = float(std::clamp(u - double(x0), 0.0, 1.0)),
                  fy = float(std::clamp(v - double(y0), 0.0, 1.0));
      float a[3], b[3], c[3], d[3];
      rgbAt(x0, y0, a);
      rgbAt(x1, y0, b);
      rgbAt(x0, y1, c);
      rgbAt(x1, y1, d);
      float* o = img.texel(i, j);
      for (int k = 0; k < 3; ++k)
        o[k] = (1 - fy) * ((1 - fx) * a[k] + fx * b[k]) + fy * ((1 - fx) * c[k] + fx * d[k]);
    }
  });
  return img;
}

}  // namespace occ
