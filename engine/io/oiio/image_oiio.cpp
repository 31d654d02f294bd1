// The image module: every call into OpenImageIO, built as a shared library that
// engine/io/image_module.cpp loads on first use (why: engine/io/image_module.hpp). It holds no
// state of its own and links nothing of the engine.
#include "engine/io/image_module.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <memory>
#include <thread>

namespace occ::image_module {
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

void* open(const std::string& path, ImageInfo& info, std::string& error) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) {
    error = "cannot read image: " + oneLine(OIIO::geterror());
    return nullptr;
  }
  const OIIO::ImageSpec& spec = in->spec();
  info.width = spec.width;
  info.height = spec.height;
  info.channels = spec.nchannels;
  const OIIO::TypeDesc base = OIIO::TypeDesc(OIIO::TypeDesc::BASETYPE(spec.format.basetype));
  info.integer = !(base == OIIO::TypeDesc::FLOAT || base == OIIO::TypeDesc::HALF ||
                   base == OIIO::TypeDesc::DOUBLE);
  info.uint8 = base == OIIO::TypeDesc::UINT8;
  info.bits = int(base.size()) * 8;
  const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
  info.linear = cs == "Linear" || cs == "linear" || cs == "scene_linear";
  return in.release();
}

bool read(void* input, int channels, float* out, const ProgressFn& progress, std::string& error) {
  auto& in = *static_cast<OIIO::ImageInput*>(input);
  ReadProgress readProgress{&progress, std::this_thread::get_id()};
  if (!in.read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, out, OIIO::AutoStride,
                     OIIO::AutoStride, OIIO::AutoStride, &ReadProgress::call, &readProgress)) {
    error = "cannot read pixels (truncated or corrupt file): " + oneLine(in.geterror());
    return false;
  }
  // Some readers (JPEG, PNG) report a truncated file as a warning and fill the rest.
  if (in.has_error()) {
    error = "truncated or corrupt file: " + oneLine(in.geterror());
    return false;
  }
  in.close();
  return true;
}

void close(void* input) {
  delete static_cast<OIIO::ImageInput*>(input);
}

bool write(const std::string& tmpPath, const std::string& kind, const WriteRequest& r,
           std::string& error) {
  const OIIO::TypeDesc type = r.stored == StoredAs::UInt8    ? OIIO::TypeDesc::UINT8
                              : r.stored == StoredAs::UInt16 ? OIIO::TypeDesc::UINT16
                                                             : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(r.width, r.height, r.channels, type);
  if (r.srgb) spec.attribute("oiio:ColorSpace", "sRGB");
  if (r.zip) spec.attribute("compression", "zip");
  if (r.attributes)
    for (const auto& [name, value] : *r.attributes) spec.attribute(name, value);
  auto out = OIIO::ImageOutput::create(kind);
  if (!out) {
    error = "cannot write: " + oneLine(OIIO::geterror());
    return false;
  }
  if (!out->open(tmpPath, spec)) {
    error = "cannot write: " + oneLine(out->geterror());
    return false;
  }
  const OIIO::TypeDesc given = r.floatPixels ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
  if (!out->write_image(given, r.pixels) || !out->close()) {
    error = "write failed: " + oneLine(out->geterror());
    return false;
  }
  return true;
}

const Api kApi{kImageModuleAbi, &open, &read, &close, &write};

}  // namespace
}  // namespace occ::image_module

extern "C" __attribute__((visibility("default"))) const occ::image_module::Api* occ_image_module() {
  return &occ::image_module::kApi;
}
