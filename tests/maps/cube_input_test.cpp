// Cube panoramas as input (engine/maps/cube_input.hpp): the orientation of every face, checked
// against direction-coded faces made with Pannellum's own convention (its WebGL cube map: the
// faces uploaded as +Z front, +X right, -Z back, -X left, +Y up, -Y down of a frame with +Z
// forward, each face in OpenGL's cube map orientation), texel-exact assembly, and the reader.
#include "engine/maps/cube_input.hpp"
#include "tests/maps/maps_test_util.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdlib>

namespace occ {
namespace {

// The direction, in occ's frame, of pixel (x, y) of a w x w face in Pannellum's cubeMap order,
// from OpenGL's cube map table (sc, tc per face; s = (sc / ma + 1) / 2, t = (tc / ma + 1) / 2)
// in Pannellum's frame (x right, y up, z forward), then z flipped (occ's forward is -Z).
Vec3d pannellumFaceDirection(int face, double x, double y, int w) {
  const double sc = 2.0 * x / w - 1.0, tc = 2.0 * y / w - 1.0;
  Vec3d p;
  switch (face) {
    case 0:
      p = {sc, -tc, 1.0};
      break;  // front: GL +Z (sc = x, tc = -y)
    case 1:
      p = {1.0, -tc, -sc};
      break;  // right: GL +X (sc = -z, tc = -y)
    case 2:
      p = {-sc, -tc, -1.0};
      break;  // back: GL -Z (sc = -x, tc = -y)
    case 3:
      p = {-1.0, -tc, sc};
      break;  // left: GL -X (sc = z, tc = -y)
    case 4:
      p = {sc, 1.0, tc};
      break;  // up: GL +Y (sc = x, tc = z)
    default:
      p = {sc, -1.0, -tc};
      break;  // down: GL -Y (sc = x, tc = -z)
  }
  return glm::normalize(Vec3d(p.x, p.y, -p.z));
}

// Six w x w faces whose texels hold their own direction (occ's frame) as RGB.
std::array<RgbImage, 6> directionCodedFaces(int w) {
  std::array<RgbImage, 6> faces;
  for (int f = 0; f < 6; ++f) {
    RgbImage& img = faces[f];
    img.width = img.height = w;
    img.rgb.resize(std::size_t(w) * w * 3);
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        const Vec3d d = pannellumFaceDirection(f, x + 0.5, y + 0.5, w);
        float* o = img.rgb.data() + (std::size_t(y) * w + x) * 3;
        o[0] = float(d.x), o[1] = float(d.y), o[2] = float(d.z);
      }
  }
  return faces;
}

TEST(CubeInput, EveryFaceOfPannellumsOrderLandsWithItsOrientation) {
  const int w = 16;
  const auto faces = directionCodedFaces(w);
  std::array<const RgbImage*, 6> ptrs{};
  for (int f = 0; f < 6; ++f) ptrs[f] = &faces[f];
  const EnvMap m = cubeFromFaces(ptrs);
  ASSERT_EQ(m.layout.kind(), LayoutKind::Cube);
  ASSERT_EQ(m.height(), w);
  ASSERT_EQ(m.width(), 6 * w);
  EXPECT_EQ(m.layout.guard(), 0);
  // Every texel holds the direction of its own centre: each face oriented right, to float
  // rounding (a face mirrored or turned would be off by up to 2).
  for (int f = 0; f < 6; ++f) {
    double worst = 0.0;
    for (int j = 0; j < w; ++j)
      for (int i = f * w; i < (f + 1) * w; ++i) {
        const float* t = m.texel(i, j);
        worst =
            std::max(worst, glm::length(Vec3d(t[0], t[1], t[2]) - m.layout.texelDirection(i, j)));
      }
    EXPECT_LT(worst, 1e-6) << "cube layout face " << f;
  }
}

TEST(CubeInput, FaceFunctionsAreEachOthersInverse) {
  for (int f = 0; f < 6; ++f)
    for (double s : {-0.9, -0.2, 0.3, 0.8})
      for (double t : {-0.7, 0.1, 0.95}) {
        const CubeFacePoint p = cubeFacePoint(cubeFaceDirection(CubeFace(f), s, t));
        EXPECT_EQ(int(p.face), f);
        EXPECT_NEAR(p.s, s, 1e-12);
        EXPECT_NEAR(p.t, t, 1e-12);
      }
  // The words of the header: the up face's top edge is towards the back, the down face's
  // towards the front, the right face's right edge towards the back.
  EXPECT_GT(cubeFaceDirection(CubeFace::Up, 0, -1).z, 0.5);
  EXPECT_LT(cubeFaceDirection(CubeFace::Down, 0, -1).z, -0.5);
  EXPECT_GT(cubeFaceDirection(CubeFace::Right, 1, 0).z, 0.5);
  EXPECT_LT(cubeFaceDirection(CubeFace::Left, 1, 0).z, -0.5);
  EXPECT_LT(cubeFaceDirection(CubeFace::Back, 1, 0).x, -0.5);
}

TEST(CubeInput, FilesAreReadAndAMissingFaceIsBlack) {
  const int w = 8;
  const auto faces = directionCodedFaces(w);
  std::array<std::string, 6> paths;
  for (int f = 0; f < 6; ++f) {
    if (f == 5) continue;  // no down face
    paths[f] = test::tmpPath(std::string(cubeFaceName(CubeFace(f))) + ".exr");
    test::writeImage(paths[f], w, w, 3, OIIO::TypeDesc::FLOAT, faces[f].rgb);
  }
  const EnvMap m = loadCubeFaces(paths);
  EXPECT_EQ(m.meta.source, "cube: front.exr, right.exr, back.exr, left.exr, up.exr, -");
  EXPECT_EQ(m.meta.pixelType, PixelType::Float);
  const float* down =
      m.texel(int(m.layout.toPixel({0, -1, 0}).x), int(m.layout.toPixel({0, -1, 0}).y));
  EXPECT_EQ(down[0], 0.0f);
  EXPECT_EQ(down[1], 0.0f);
  const Vec2d up = m.layout.toPixel({0.1, 1, 0.2});
  const float* u = m.texel(int(up.x), int(up.y));
  EXPECT_GT(u[1], 0.9f);  // the up face's texels point up
}

TEST(CubeInput, MismatchedFacesNameTheFile) {
  std::array<std::string, 6> paths;
  for (int f = 0; f < 6; ++f) {
    const int w = f == 3 ? 4 : 8;
    paths[f] = test::tmpPath(std::string("f").append(std::to_string(f)).append(".exr"));
    test::writeImage(paths[f], w, w, 3, OIIO::TypeDesc::FLOAT, std::vector<float>(w * w * 3, 1.0f));
  }
  test::expectMapError([&] { loadCubeFaces(paths); }, paths[3],
                       "left face: 4 x 4 differs from the front face's 8 x 8");
  const std::string wide = test::tmpPath("wide.exr");
  test::writeImage(wide, 8, 4, 3, OIIO::TypeDesc::FLOAT, std::vector<float>(8 * 4 * 3, 1.0f));
  paths[3] = wide;
  test::expectMapError([&] { loadCubeFaces(paths); }, wide, "left face: 8 x 4 is not square");
  paths[3] = test::tmpPath("missing.png");
  test::expectMapError([&] { loadCubeFaces(paths); }, paths[3], "no such file");
}

TEST(CubeInput, EightBitFacesAreDecodedFromSrgbUnlessAskedNotTo) {
  const std::string png = test::tmpPath("face.png");
  test::writeImage(png, 4, 4, 3, OIIO::TypeDesc::UINT8,
                   std::vector<float>(4 * 4 * 3, 128.0f / 255.0f));
  const RgbImage lin = readRgbImage(png, true);
  EXPECT_TRUE(lin.integer);
  EXPECT_NEAR(lin.rgb[5], 0.21586, 1e-4);  // ((128/255 + 0.055) / 1.055)^2.4, as loadPanoramaOrMap
  const RgbImage raw = readRgbImage(png, false);
  EXPECT_FLOAT_EQ(raw.rgb[5], 128.0f / 255.0f);
}

TEST(CubeInput, OccConvertCubeKeepsEveryFacesOrientationThroughTheResampler) {
  const int w = 32;
  const auto faces = directionCodedFaces(w);
  std::string args = " convert --layout latlong --width 256 --pixel-type float --cube";
  for (int f = 0; f < 6; ++f) {
    const std::string p = test::tmpPath(std::string(cubeFaceName(CubeFace(f))) + ".exr");
    test::writeImage(p, w, w, 3, OIIO::TypeDesc::FLOAT, faces[f].rgb);
    args += " '" + p + "'";
  }
  const std::string out = test::tmpPath("cube-latlong.exr");
  const int rc = std::system(
      (std::string("'") + OCC_BINARY + "'" + args + " '" + out + "' >/dev/null").c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << args;
  const EnvMap m = readMap(out);
  EXPECT_EQ(m.meta.source, "cube: front.exr, right.exr, back.exr, left.exr, up.exr, down.exr");
  // Away from the cube's edges (where a texel's footprint spans two faces) every latlong texel
  // holds its own direction, up to the box filter's averaging over its footprint.
  double worst = 0.0;
  int checked = 0;
  for (int j = 0; j < m.height(); j += 3)
    for (int i = 0; i < m.width(); i += 3) {
      const Vec3d d = m.layout.texelDirection(i, j);
      const CubeFacePoint p = cubeFacePoint(d);
      if (std::max(std::abs(p.s), std::abs(p.t)) > 0.9) continue;
      const float* t = m.texel(i, j);
      worst = std::max(worst, glm::length(Vec3d(t[0], t[1], t[2]) - d));
      ++checked;
    }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(worst, 0.005);  // measured 0.0015; a face mirrored or turned is off by up to 2
}

}  // namespace
}  // namespace occ
