#include "engine/io/image.hpp"

#include "engine/io/atomic_write.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <thread>

namespace occ {

namespace {

// OpenImageIO's messages can span lines; a FileError is one line.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// OpenImageIO's progress callback, forwarded to a ProgressFn from the thread that started the
// read only (ProgressFn's contract); never asks to abort.
struct ReadProgress {
  const ProgressFn* fn;
  std::thread::id caller;
  static bool call(void* self, float done) {
    const auto* p = static_cast<const ReadProgress*>(self);
    if (*p->fn && std::this_thread::get_id() == p->caller)
      (*p->fn)(std::clamp(double(done), 0.0, 1.0));
    return false;
  }
};

void write(const std::string& path, std::string_view format, OIIO::ImageSpec spec,
           const void* pixels, OIIO::TypeDesc given = OIIO::TypeDesc::UNKNOWN) {
  if (given == OIIO::TypeDesc::UNKNOWN) given = spec.format;
  const std::string kind = format.empty() ? path : std::string(format);
  writeFileAtomically(path, [&](const std::string& tmp) {
    auto out = OIIO::ImageOutput::create(kind);
    if (!out) throw FileError(path + ": cannot write: " + oneLine(OIIO::geterror()));
    if (!out->open(tmp, spec))
      throw FileError(path + ": cannot write: " + oneLine(out->geterror()));
    if (!out->write_image(given, pixels) || !out->close())
      throw FileError(path + ": write failed: " + oneLine(out->geterror()));
  });
}

}  // namespace

struct ImageReader::Input {
  std::unique_ptr<OIIO::ImageInput> in;
};

ImageReader::ImageReader(const std::string& path) : path_(path), in_(std::make_unique<Input>()) {
  in_->in = OIIO::ImageInput::open(path);
  if (!in_->in) throw FileError(path + ": cannot read image: " + oneLine(OIIO::geterror()));
  const OIIO::ImageSpec& spec = in_->in->spec();
  info_.width = spec.width;
  info_.height = spec.height;
  info_.channels = spec.nchannels;
  const OIIO::TypeDesc base = OIIO::TypeDesc(OIIO::TypeDesc::BASETYPE(spec.format.basetype));
  info_.integer = !(base == OIIO::TypeDesc::FLOAT || base == OIIO::TypeDesc::HALF ||
                    base == OIIO::TypeDesc::DOUBLE);
  info_.uint8 = base == OIIO::TypeDesc::UINT8;
  info_.bits = int(base.size()) * 8;
  const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
  info_.linear = cs == "Linear" || cs == "linear" || cs == "scene_linear";
}

ImageReader::~ImageReader() = default;

void ImageReader::read(int channels, float* out, const ProgressFn& progress) {
  OIIO::ImageInput& in = *in_->in;
  ReadProgress readProgress{&progress, std::this_thread::get_id()};
  if (!in.read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, out, OIIO::AutoStride,
                     OIIO::AutoStride, OIIO::AutoStride, &ReadProgress::call, &readProgress))
    throw FileError(path_ +
                    ": cannot read pixels (truncated or corrupt file): " + oneLine(in.geterror()));
  // Some readers (JPEG, PNG) report a truncated file as a warning and fill the rest.
  if (in.has_error())
    throw FileError(path_ + ": truncated or corrupt file: " + oneLine(in.geterror()));
  in.close();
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
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  for (const auto& [name, value] : attributes) spec.attribute(name, value);
  write(path, format, spec, srgb8);
}

void writeImage(const std::string& path, int width, int height, int channels, const float* linear,
                std::string_view format) {
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::FLOAT);
  spec.attribute("compression", "zip");
  write(path, format, spec, linear);
}

void writeImageStored(const std::string& path, int width, int height, int channels,
                      const float* values, StoredAs as, std::string_view format) {
  const OIIO::TypeDesc type = as == StoredAs::UInt8    ? OIIO::TypeDesc::UINT8
                              : as == StoredAs::UInt16 ? OIIO::TypeDesc::UINT16
                                                       : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(width, height, channels, type);
  if (as == StoredAs::Float) spec.attribute("compression", "zip");
  write(path, format, spec, values, OIIO::TypeDesc::FLOAT);
}

}  // namespace occ
