// Compares two 8-bit RGB PNGs of the same size, for the Xvfb test of occ view:
//   occ_viewer_png_compare A.png B.png --max-diff N --max-fraction F   (must match)
//   occ_viewer_png_compare A.png B.png --min-fraction F                 (must differ)
//   occ_viewer_png_compare A.png B.png --min-psnr DB                    (must be alike)
// Prints the largest channel difference, the fraction of pixels differing at all and the PSNR
// (dB over every channel, "inf" when equal); exit 0 when
// the condition holds, 1 when not (saying what differs), 2 for unreadable input.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

bool read(const char* path, int& w, int& h, std::vector<unsigned char>& rgb) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::fprintf(stderr, "%s: cannot read: %s\n", path, OIIO::geterror().c_str());
    return false;
  }
  const OIIO::ImageSpec& s = in->spec();
  w = s.width, h = s.height;
  std::vector<unsigned char> all(std::size_t(w) * h * s.nchannels);
  if (!in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::UINT8, all.data())) return false;
  rgb.resize(std::size_t(w) * h * 3);
  for (std::size_t i = 0; i < std::size_t(w) * h; ++i)
    for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = all[i * s.nchannels + std::min(c, s.nchannels - 1)];
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s A.png B.png (--max-diff N --max-fraction F | --min-fraction F | --min-psnr DB)\n", argv[0]);
    return 2;
  }
  int maxDiff = -1;
  double maxFraction = -1, minFraction = -1, minPsnr = -1;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--max-diff")) maxDiff = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--max-fraction")) maxFraction = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--min-fraction")) minFraction = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--min-psnr")) minPsnr = std::atof(argv[i + 1]);
  }
  int wa, ha, wb, hb;
  std::vector<unsigned char> a, b;
  if (!read(argv[1], wa, ha, a) || !read(argv[2], wb, hb, b)) return 2;
  if (wa != wb || ha != hb) {
    std::printf("size differs: %s is %dx%d, %s is %dx%d\n", argv[1], wa, ha, argv[2], wb, hb);
    return 1;
  }
  int worst = 0, wx = 0, wy = 0;
  long differing = 0;
  double squares = 0;
  for (std::size_t i = 0; i < a.size(); ++i) squares += double(a[i] - b[i]) * double(a[i] - b[i]);
  const double mse = squares / double(a.size());
  const double psnr = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : INFINITY;
  for (int y = 0; y < ha; ++y)
    for (int x = 0; x < wa; ++x) {
      int d = 0;
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = (std::size_t(y) * wa + x) * 3 + c;
        d = std::max(d, std::abs(int(a[i]) - int(b[i])));
      }
      if (d > 0) ++differing;
      if (d > worst) worst = d, wx = x, wy = y;
    }
  const double fraction = double(differing) / (double(wa) * ha);
  std::printf(
      "%dx%d: largest channel difference %d (at %d, %d), %.4f %% of pixels differ, PSNR %.2f dB\n",
      wa, ha, worst, wx, wy, 100.0 * fraction, psnr);
  bool ok = true;
  if (maxDiff >= 0 && worst > maxDiff) {
    std::printf("FAIL: difference %d > %d\n", worst, maxDiff);
    ok = false;
  }
  if (maxFraction >= 0 && fraction > maxFraction) {
    std::printf("FAIL: %.4f %% of pixels differ > %.4f %%\n", 100 * fraction, 100 * maxFraction);
    ok = false;
  }
  if (minPsnr >= 0 && !(psnr >= minPsnr)) {
    std::printf("FAIL: PSNR %.2f dB < %.2f dB\n", psnr, minPsnr);
    ok = false;
  }
  if (minFraction >= 0 && fraction < minFraction) {
    std::printf("FAIL: only %.4f %% of pixels differ, expected at least %.4f %%\n", 100 * fraction,
                100 * minFraction);
    ok = false;
  }
  return ok ? 0 : 1;
}
