// The boundary between engine/io/image.cpp and the image module (engine/io/oiio/), the shared
// library that holds every call into OpenImageIO. OpenImageIO pulls in some 260 libraries (GDAL,
// OpenVDB, FFmpeg, ...) whose loading and symbol binding cost about 0.4 s and 130 MiB at start-up,
// so occ does not link it: the module is loaded with dlopen the first time a file needs it (an
// input panorama, a JPEG, a format other than the PNG and OpenEXR files image.cpp writes and reads
// itself). Both sides are built from this tree by the same compiler; kImageModuleAbi changes with
// this table.
#pragma once

#include "engine/io/image.hpp"

#include <string>

namespace occ::image_module {

inline constexpr int kImageModuleAbi = 1;

// The file name of the module, and the symbol it exports (extern "C", returns its table).
inline constexpr const char* kFileName = "libocc_image_oiio.so";
inline constexpr const char* kEntryPoint = "occ_image_module";

struct WriteRequest {
  int width = 0, height = 0, channels = 0;
  const void* pixels = nullptr;  // row-major, top row first
  bool floatPixels = false;      // pixels are float (else 8-bit unsigned)
  StoredAs stored = StoredAs::UInt8;
  bool srgb = false;  // the file says its values are sRGB-encoded
  bool zip = false;   // ZIP compression (OpenEXR)
  const ImageAttributes* attributes = nullptr;
};

// Every function reports failure by returning false (or null) with `error` set to the message's
// tail after "PATH: " (e.g. "cannot read image: ..."), on one line.
struct Api {
  int abi = 0;
  void* (*open)(const std::string& path, ImageInfo& info, std::string& error) = nullptr;
  bool (*read)(void* input, int channels, float* out, const ProgressFn& progress,
               std::string& error) = nullptr;
  void (*close)(void* input) = nullptr;
  // Writes tmpPath as `kind` (an OpenImageIO format name, or the final path whose extension
  // names it).
  bool (*write)(const std::string& tmpPath, const std::string& kind, const WriteRequest& request,
                std::string& error) = nullptr;
};

// The module's table, loaded on the first call (thread safe). Looks for kFileName beside the
// running executable (/proc/self/exe), then at the path the build put it (OCC_IMAGE_MODULE_PATH).
// Throws FileError "PATH: cannot read image: ..." (reading) or "PATH: cannot write: ..." naming
// every place it looked when the module is missing or does not load.
const Api& api(const std::string& path, bool reading);

// Whether the module has been loaded into this process.
bool loaded();

}  // namespace occ::image_module
