// The image files engine/io/image.cpp reads and writes without the image module (OpenImageIO):
// the formats of the commands' own output and goldens, 8-bit PNG through libpng and float
// OpenEXR through OpenEXR, so that rendering, playing and viewing never load OpenImageIO.
// Internal to engine/io.
#pragma once

#include "engine/io/image.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace occ::native {

// 8-bit PNG of 1 to 4 channels (grey, grey + alpha, RGB, RGBA), sRGB-encoded (an sRGB chunk),
// compressed for speed. Returns false with `error` set (libpng's message) on failure.
bool writePng(const std::string& path, int width, int height, int channels,
              const std::uint8_t* pixels, std::string& error);

// Float OpenEXR, channels R, G, B (and A for 4), ZIP compression, as OpenImageIO names and
// compresses them. Throws std::exception (OpenEXR's) on failure.
void writeExr(const std::string& path, int width, int height, int channels, const float* pixels);

// An OpenEXR file whose first part holds exactly the channels R, G, B (and A), of one pixel type,
// not subsampled: the files writeExr writes, goldens, most panoramas. Others (and anything
// OpenEXR refuses) are left to the image module, which also words the errors.
class ExrInput {
 public:
  // Null when the file is not such a file.
  static std::unique_ptr<ExrInput> open(const std::string& path, ImageInfo& info);
  ~ExrInput();
  // As ImageReader::read; throws std::exception (OpenEXR's) on a truncated or corrupt file.
  void read(int channels, float* out, const ProgressFn& progress);

 private:
  struct File;
  explicit ExrInput(std::unique_ptr<File> file);
  std::unique_ptr<File> file_;
};

}  // namespace occ::native
