// Cube panoramas as input: six square face images, in the order front, right, back, left, up,
// down, each as a viewer facing that way sees it (the faces of Pannellum's `cubeMap`, of its and
// Marzipano's tiles, of a skybox): front looks along -Z with +X to the right, right along +X
// with +Z (back) to the right, back along +Z, left along -X; up looks along +Y with the back (+Z)
// at the top of the image and +X to the right, down along -Y with the front (-Z) at the top.
// They become one EnvMap of the `cube` layout (engine/geometry/layout.hpp, OpenGL's face order
// and orientation), texel for texel: a face of F x F texels is the layout's N = F (delta = 2 / F),
// and every texel centre of the layout is a texel centre of a face, so nothing is resampled.
// convert() then takes it to any layout.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/maps/map_file.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace occ {

enum class CubeFace : std::uint8_t { Front, Right, Back, Left, Up, Down };
inline constexpr int kCubeFaceCount = 6;

// "front", "right", "back", "left", "up", "down".
const char* cubeFaceName(CubeFace f);

// The unit direction through face coordinates (s, t) in [-1, 1]: s to the right, t down the
// image (the face's centre at 0, 0).
Vec3d cubeFaceDirection(CubeFace face, double s, double t);

// The face a direction hits and its (s, t) there (any finite non-zero direction).
struct CubeFacePoint {
  CubeFace face;
  double s, t;
};
CubeFacePoint cubeFacePoint(const Vec3d& d);

// An image's pixels as float RGB, row-major, top row first (3 floats a pixel).
struct RgbImage {
  int width = 0, height = 0;
  std::vector<float> rgb;
  bool integer = false;  // stored as integers (8 or 16 bit) in its file
  int bits = 32;         // bits a channel in its file: 8, 16 (integers) or 16, 32 (floats)
};

// Reads any image OpenImageIO reads into RGB (greyscale becomes grey RGB, alpha and further
// channels are dropped). decodeSrgb: integer images are linearised from sRGB unless the file
// says it is linear, as loadPanoramaOrMap does; otherwise values are as stored (integers
// scaled to [0, 1]). Throws MapError (message starts with path) for a missing, unreadable,
// truncated or zero-size image, or one larger than maxBytes as float RGB.
RgbImage readRgbImage(const std::string& path, bool decodeSrgb,
                      std::int64_t maxBytes = kDefaultMaxMapBytes);

// Width and height of an image from its header (no pixels read); MapError when it does not open.
std::pair<int, int> imageDimensions(const std::string& path);

// Six faces (nullptr: a missing face, black) into a cube-layout map with guard 0: every face
// present must be square and all of the same size. meta.source is left empty. Throws MapError
// naming the face that does not fit.
EnvMap cubeFromFaces(const std::array<const RgbImage*, kCubeFaceCount>& faces);

// Reads the six face images (linear, as readRgbImage with decodeSrgb) and assembles them; an
// empty path is a missing face (black). meta.source is "cube: FRONT, RIGHT, ..." (file names,
// "-" for a missing face). Reports the fraction read from the calling thread.
EnvMap loadCubeFaces(const std::array<std::string, kCubeFaceCount>& paths,
                     std::int64_t maxBytes = kDefaultMaxMapBytes, const ProgressFn& progress = {});

}  // namespace occ
