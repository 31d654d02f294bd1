#include "engine/io/image.hpp"

#include "engine/io/atomic_write.hpp"
#include "engine/io/image_module.hpp"
#include "engine/io/image_native.hpp"
#include "engine/io/path.hpp"

#include <exception>

namespace occ {

namespace {

// The file type a write produces: "png", "openexr" or another OpenImageIO name (or path itself,
// whose extension then names it, as OpenImageIO's ImageOutput::create takes either).
enum class Kind { Png, Exr, Other };
Kind kindOf(const std::string& path, std::string_view format) {
  const std::string name = format.empty() ? lowerExtension(path) : std::string(format);
  if (name == "png" || name == ".png") return Kind::Png;
  if (name == "openexr" || name == "exr" || name == ".exr") return Kind::Exr;
  return Kind::Other;
}

image_module::WriteRequest request(int width, int height, int channels, const void* pixels) {
  image_module::WriteRequest r;
  r.width = width;
  r.height = height;
  r.channels = channels;
  r.pixels = pixels;
  return r;
}

void writeThroughModule(const std::string& path, std::string_view format,
                        const image_module::WriteRequest& request) {
  const image_module::Api& module = image_module::api(path, false);
  const std::string kind = format.empty() ? path : std::string(format);
  writeFileAtomically(path, [&](const std::string& tmp) {
    std::string error;
    if (!module.write(tmp, kind, request, error)) throw FileError(path + ": " + error);
  });
}

// Writes float pixels as OpenEXR without the module; false when the request is not one it
// takes (channel counts other than 3 and 4).
bool writeExrNatively(const std::string& path, int width, int height, int channels,
                      const float* pixels) {
  if (channels != 3 && channels != 4) return false;
  writeFileAtomically(path, [&](const std::string& tmp) {
    try {
      native::writeExr(tmp, width, height, channels, pixels);
    } catch (const std::exception& e) {
      throw FileError(path + ": write failed: " + e.what());
    }
  });
  return true;
}

}  // namespace

struct ImageReader::Input {
  std::unique_ptr<native::ExrInput> exr;  // the file as read without the module, or
  void* module = nullptr;                 // the module's handle
  ~Input() {
    if (module) image_module::api("", true).close(module);
  }
};

ImageReader::ImageReader(const std::string& path) : path_(path), in_(std::make_unique<Input>()) {
  if (lowerExtension(path) == ".exr") in_->exr = native::ExrInput::open(path, info_);
  if (in_->exr) return;
  const image_module::Api& module = image_module::api(path, true);
  std::string error;
  in_->module = module.open(path, info_, error);
  if (!in_->module) throw FileError(path + ": " + error);
}

ImageReader::~ImageReader() = default;

void ImageReader::read(int channels, float* out, const ProgressFn& progress) {
  if (in_->exr) {
    try {
      in_->exr->read(channels, out, progress);
      in_->exr.reset();
      return;
    } catch (const std::exception&) {
      // A truncated or corrupt file: read it again through the module, which words the error
      // as for every other format.
      in_->exr.reset();
      ImageInfo info;
      std::string error;
      in_->module = image_module::api(path_, true).open(path_, info, error);
      if (!in_->module) throw FileError(path_ + ": " + error);
    }
  }
  const image_module::Api& module = image_module::api(path_, true);
  std::string error;
  if (!module.read(in_->module, channels, out, progress, error))
    throw FileError(path_ + ": " + error);
}

FloatImage readImage(const std::string& path, int channels) {
  ImageReader r(path);
  const ImageInfo& info = r.info();
  if (info.channels < channels)
    throw FileError(path + ": has " + std::to_string(info.channels) + " channels, expected " +
                    std::to_string(channels));
  FloatImage img;
  img.width = info.width;
  img.height = info.height;
  img.channels = channels;
  img.pixels.resize(std::size_t(img.width) * std::size_t(img.height) * std::size_t(channels));
  r.read(channels, img.pixels.data());
  return img;
}

void writeImage(const std::string& path, int width, int height, int channels,
                const std::uint8_t* srgb8, std::string_view format,
                const ImageAttributes& attributes) {
  if (attributes.empty() && kindOf(path, format) == Kind::Png && channels >= 1 && channels <= 4) {
    writeFileAtomically(path, [&](const std::string& tmp) {
      std::string error;
      if (!native::writePng(tmp, width, height, channels, srgb8, error))
        throw FileError(path + ": write failed: " + error);
    });
    return;
  }
  image_module::WriteRequest r = request(width, height, channels, srgb8);
  r.stored = StoredAs::UInt8;
  r.srgb = true;
  r.attributes = &attributes;
  writeThroughModule(path, format, r);
}

void writeImage(const std::string& path, int width, int height, int channels, const float* linear,
                std::string_view format) {
  // The same file: float, ZIP-compressed where the format has compression.
  writeImageStored(path, width, height, channels, linear, StoredAs::Float, format);
}

void writeImageStored(const std::string& path, int width, int height, int channels,
                      const float* values, StoredAs as, std::string_view format) {
  if (as == StoredAs::Float && kindOf(path, format) == Kind::Exr &&
      writeExrNatively(path, width, height, channels, values))
    return;
  image_module::WriteRequest r = request(width, height, channels, values);
  r.floatPixels = true;
  r.stored = as;
  r.zip = as == StoredAs::Float;
  writeThroughModule(path, format, r);
}

bool imageModuleLoaded() {
  return image_module::loaded();
}

}  // namespace occ
