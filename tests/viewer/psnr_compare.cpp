// The PSNR of two 8-bit PNGs of the same size, for the Xvfb test of occ view's two renderers
// (tests/viewer/gpu_xvfb.sh):
//   occ_viewer_psnr A.png B.png --min-db D
// Prints the PSNR (dB, over every channel; "inf" when equal); exit 0 when it is at least D, 1 when
// not, 2 for unreadable input or different sizes.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
    for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = all[i * s.nchannels + (c < s.nchannels ? c : 0)];
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 || std::strcmp(argv[3], "--min-db") != 0) {
    std::fprintf(stderr, "usage: occ_viewer_psnr A.png B.png --min-db D\n");
    return 2;
  }
  int wa, ha, wb, hb;
  std::vector<unsigned char> a, b;
  if (!read(argv[1], wa, ha, a) || !read(argv[2], wb, hb, b)) return 2;
  if (wa != wb || ha != hb) {
    std::fprintf(stderr, "%s is %dx%d, %s is %dx%d\n", argv[1], wa, ha, argv[2], wb, hb);
    return 2;
  }
  double se = 0;
  for (std::size_t k = 0; k < a.size(); ++k) se += std::pow(double(a[k]) - double(b[k]), 2.0);
  const double mse = se / double(a.size());
  const double db = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : INFINITY;
  const double min = std::atof(argv[4]);
  std::printf("PSNR %.2f dB (at least %.2f wanted)\n", db, min);
  return db >= min ? 0 : 1;
}
