// Photographs made at test time for the build and import tests: a scene given as radiance per
// direction, written as an equirectangular image or as cube faces, scratch folders, and a way to
// run the occ command.
#pragma once

#include "engine/geometry/direction.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace occ::test {

using Scene = std::function<Vec3d(const Vec3d&)>;

// Direction-coded with detail: RGB from the direction itself (any face turned or mirrored, any
// sign of yaw or pitch wrong shows at once) plus a pattern a few degrees across (a shift of a
// fraction of a degree shows in PSNR).
inline Vec3d codedScene(const Vec3d& d) {
  const double w =
      0.15 * std::sin(9.0 * d.x + 2.0) * std::sin(7.0 * d.y - 1.0) * std::sin(8.0 * d.z + 0.5);
  return {0.55 + 0.4 * d.x + w, 0.55 + 0.4 * d.y - w, 0.55 + 0.4 * d.z + 0.5 * w};
}

// A fresh scratch folder for this test (removed first).
inline std::filesystem::path scratchDir(const std::string& group) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir =
      std::filesystem::path(OCC_TEST_TMP) / group /
      (std::string(info->test_suite_name()) + "." + info->name() + "." + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writePixels(const std::string& path, int w, int h, const std::vector<float>& rgb,
                        OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, 3, type))) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data())) << out->geterror();
  out->close();
}

// The scene as a w x w/2 equirectangular image (pixel centres, Hugin's convention: yaw 0 at the
// centre, growing to the right; pitch up).
inline void writeEquirect(const std::string& path, int w, const Scene& scene) {
  const int h = w / 2;
  std::vector<float> rgb(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double lambda = ((x + 0.5) / w - 0.5) * kTwoPi, phi = (0.5 - (y + 0.5) / h) * kPi;
      const Vec3d v = scene(fromLatLong(lambda, phi));
      float* o = rgb.data() + (std::size_t(y) * w + x) * 3;
      o[0] = float(v.x), o[1] = float(v.y), o[2] = float(v.z);
    }
  writePixels(path, w, h, rgb);
}

// The scene as an image of `w` x `h` pixels whose pixel (x, y) looks along dir(x + 0.5, y + 0.5).
inline void writeImageOf(const std::string& path, int w, int h, const Scene& scene,
                         const std::function<Vec3d(double, double)>& dir) {
  std::vector<float> rgb(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec3d v = scene(dir(x + 0.5, y + 0.5));
      float* o = rgb.data() + (std::size_t(y) * w + x) * 3;
      o[0] = float(v.x), o[1] = float(v.y), o[2] = float(v.z);
    }
  writePixels(path, w, h, rgb);
}

inline void writeText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Run {
  int status = -1;
  std::string out, err;
};

// Runs `occ ARGS` in `cwd` with stdout and stderr captured (so neither is a terminal).
inline Run runOcc(const std::filesystem::path& cwd, const std::string& args) {
  const auto o = cwd / ".stdout.txt", e = cwd / ".stderr.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && '" + std::string(OCC_BINARY) + "' " + args +
                          " >'" + o.string() + "' 2>'" + e.string() + "'";
  const int rc = std::system(cmd.c_str());
  Run r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, readText(o), readText(e)};
  std::filesystem::remove(o);
  std::filesystem::remove(e);
  return r;
}

// The last line of a command's output.
inline std::string lastLine(const std::string& s) {
  std::string t = s;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  const auto nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

}  // namespace occ::test
