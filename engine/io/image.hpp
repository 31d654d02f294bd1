// The one image reader and writer of the project: panoramas in any format OpenImageIO reads
// (EXR, HDR, TIFF, PNG, JPEG, ...), goldens, and every picture written (tone-mapped frames,
// linear EXR frames, heatmaps, contact sheets, screenshots). 8-bit PNG output and RGB(A) OpenEXR
// files are written and read here directly (libpng, OpenEXR); everything else goes through the
// image module, the shared library that holds OpenImageIO and is loaded on first use
// (engine/io/image_module.hpp). Every error is a FileError whose message starts with the path;
// every write is atomic (engine/io/atomic_write.hpp). Nothing else in the project includes
// OpenImageIO's headers.
#pragma once

#include "engine/io/file_error.hpp"
#include "engine/io/progress.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace occ {

struct ImageInfo {
  int width = 0, height = 0, channels = 0;
  bool integer = false;  // stored as integers (8-bit, 16-bit, ...), else as floating point
  bool uint8 = false;    // stored as 8-bit unsigned integers (most PNG and JPEG files)
  bool linear = false;   // the file says its values are linear light (oiio:ColorSpace)
  int bits = 32;         // bits a channel in the file: 8, 16 (integers, half) or 32
};

// An image file open for reading: the header is read on construction, the pixels by read(), so
// that a caller can check the size against a budget and allocate the destination itself.
class ImageReader {
 public:
  // Throws FileError "PATH: cannot read image: ..." when the file is not an image OpenImageIO
  // reads.
  explicit ImageReader(const std::string& path);
  ~ImageReader();
  ImageReader(const ImageReader&) = delete;
  ImageReader& operator=(const ImageReader&) = delete;

  const ImageInfo& info() const { return info_; }
  // The first `channels` channels (1 to info().channels) of every pixel as float, row-major, top
  // row first, into out (width * height * channels floats), then closes the file. Reports the
  // fraction read from the calling thread. Throws FileError for a truncated or corrupt file (also
  // when the reader only warns and fills the rest, as JPEG and PNG readers do).
  void read(int channels, float* out, const ProgressFn& progress = {});

 private:
  struct Input;
  std::string path_;
  std::unique_ptr<Input> in_;
  ImageInfo info_;
};

struct FloatImage {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width * height * channels, row-major, top row first
};

// A whole image's first `channels` channels as float. Throws FileError also when the file has
// fewer channels.
FloatImage readImage(const std::string& path, int channels);

// Writes width x height pixels of `channels` values, row-major, top row first, atomically. The
// file type is `format` (an OpenImageIO format name: "png", "openexr", ...) or, when empty, the
// one path's extension names. 8-bit values are sRGB-encoded (the file says so); float values are
// linear (OpenEXR files get ZIP compression). Throws FileError naming path.
// Metadata written with an image, as OpenImageIO names it ("GPano:PoseHeadingDegrees", "Artist",
// ...): each format keeps what it can store (JPEG writes GPano fields into its XMP packet).
using ImageAttributes = std::vector<std::pair<std::string, std::string>>;
void writeImage(const std::string& path, int width, int height, int channels,
                const std::uint8_t* srgb8, std::string_view format = {},
                const ImageAttributes& attributes = {});
void writeImage(const std::string& path, int width, int height, int channels, const float* linear,
                std::string_view format = {});

// How writeImageStored keeps float values: 8 or 16-bit integers (values in [0, 1] scaled to the
// integer range, no transfer curve applied: for values already encoded, e.g. copied from an
// 8-bit photograph) or 32-bit float.
enum class StoredAs { UInt8, UInt16, Float };
void writeImageStored(const std::string& path, int width, int height, int channels,
                      const float* values, StoredAs as, std::string_view format = {});

// Whether this process has loaded the image module (and with it OpenImageIO).
bool imageModuleLoaded();

}  // namespace occ
