#include "engine/io/image_native.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace occ::native {

namespace {

// libpng reports errors by calling these, then longjmp-ing back to writePng's setjmp; nothing
// is printed.
struct PngErrors {
  char message[256] = "unknown error";
};
[[noreturn]] void pngError(png_structp png, png_const_charp what) {
  auto* e = static_cast<PngErrors*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", what ? what : "unknown error");
  png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

// Only plain values live across the setjmp (no destructors run on the longjmp).
bool writePngRows(std::FILE* file, int width, int height, int channels, const std::uint8_t* pixels,
                  PngErrors& errors) {
  static constexpr int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                        PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &errors, pngError, pngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, kColorTypes[channels - 1],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  // zlib level 1 with the Paeth filter on every row: a 1280 x 800 frame in a tenth of the time
  // of libpng's default (level 6, adaptive filters), 23 % larger (docs/measurements.md).
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_PAETH);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  const std::size_t row = std::size_t(width) * std::size_t(channels);
  for (int y = 0; y < height; ++y) png_write_row(png, pixels + std::size_t(y) * row);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

bool writePng(const std::string& path, int width, int height, int channels,
              const std::uint8_t* pixels, std::string& error) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) {
    error = std::strerror(errno);
    return false;
  }
  PngErrors errors;
  const bool ok = writePngRows(file, width, height, std::clamp(channels, 1, 4), pixels, errors);
  const bool closed = std::fclose(file) == 0;
  if (!ok) error = errors.message;
  if (ok && !closed) error = std::strerror(errno);
  return ok && closed;
}

namespace {

const char* const kChannelNames[] = {"R", "G", "B", "A"};

}  // namespace

void writeExr(const std::string& path, int width, int height, int channels, const float* pixels) {
  Imf::Header header(width, height);
  header.compression() = Imf::ZIP_COMPRESSION;
  Imf::FrameBuffer fb;
  const std::size_t xStride = sizeof(float) * std::size_t(channels);
  const std::size_t yStride = xStride * std::size_t(width);
  for (int c = 0; c < channels; ++c) {
    header.channels().insert(kChannelNames[c], Imf::Channel(Imf::FLOAT));
    // OpenEXR's slices take a non-const base; it only reads through it when writing.
    char* base = reinterpret_cast<char*>(const_cast<float*>(pixels + c));
    fb.insert(kChannelNames[c], Imf::Slice(Imf::FLOAT, base, xStride, yStride));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(height);
}

struct ExrInput::File {
  Imf::InputFile in;
  explicit File(const char* path) : in(path) {}
};

ExrInput::ExrInput(std::unique_ptr<File> file) : file_(std::move(file)) {}
ExrInput::~ExrInput() = default;

std::unique_ptr<ExrInput> ExrInput::open(const std::string& path, ImageInfo& info) {
  std::unique_ptr<File> file;
  try {
    file = std::make_unique<File>(path.c_str());
  } catch (const std::exception&) {
    return nullptr;  // the module reads it, or says why not
  }
  const Imf::Header& h = file->in.header();
  const Imf::ChannelList& list = h.channels();
  int n = 0;
  const Imf::Channel* first = nullptr;
  for (auto it = list.begin(); it != list.end(); ++it, ++n) {
    const Imf::Channel& ch = it.channel();
    if (!first) first = &ch;
    if (ch.type != first->type || ch.xSampling != 1 || ch.ySampling != 1) return nullptr;
  }
  if (n != 3 && n != 4) return nullptr;
  for (int c = 0; c < n; ++c)
    if (!list.findChannel(kChannelNames[c])) return nullptr;
  const Imath::Box2i dw = h.dataWindow();
  info.width = dw.max.x - dw.min.x + 1;
  info.height = dw.max.y - dw.min.y + 1;
  info.channels = n;
  info.integer = first->type == Imf::UINT;
  info.uint8 = false;
  info.bits = first->type == Imf::HALF ? 16 : 32;
  info.linear = true;  // OpenImageIO says oiio:ColorSpace "Linear" of every OpenEXR file
  return std::unique_ptr<ExrInput>(new ExrInput(std::move(file)));
}

void ExrInput::read(int channels, float* out, const ProgressFn& progress) {
  Imf::InputFile& in = file_->in;
  const Imath::Box2i dw = in.header().dataWindow();
  const int width = dw.max.x - dw.min.x + 1;
  const std::size_t xStride = sizeof(float) * std::size_t(channels);
  const std::size_t yStride = xStride * std::size_t(width);
  // The slices' base is where pixel (0, 0) of the file's coordinates would be: the data window
  // may start anywhere.
  char* origin = reinterpret_cast<char*>(reinterpret_cast<std::intptr_t>(out) -
                                         std::intptr_t(dw.min.x) * std::intptr_t(xStride) -
                                         std::intptr_t(dw.min.y) * std::intptr_t(yStride));
  Imf::FrameBuffer fb;
  for (int c = 0; c < channels; ++c)
    fb.insert(kChannelNames[c],
              Imf::Slice(Imf::FLOAT, origin + c * sizeof(float), xStride, yStride));
  in.setFrameBuffer(fb);
  // In bands, so that a long read reports how far it got.
  const int height = dw.max.y - dw.min.y + 1;
  const int band = std::max(16, height / 64);
  for (int y = dw.min.y; y <= dw.max.y; y += band) {
    in.readPixels(y, std::min(y + band - 1, dw.max.y));
    if (progress) progress(std::min(1.0, double(y + band - dw.min.y) / double(height)));
  }
}

}  // namespace occ::native
