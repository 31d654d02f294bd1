#include "engine/io/xmp.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>

namespace occ {

namespace {

constexpr std::size_t kScanLimit = std::size_t(16) << 20;

std::uint32_t be32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}

bool readAt(std::ifstream& f, std::uint64_t pos, void* out, std::size_t n) {
  f.clear();
  f.seekg(std::streamoff(pos));
  f.read(static_cast<char*>(out), std::streamsize(n));
  return f.gcount() == std::streamsize(n);
}

// JPEG: markers from the start of the file up to the first scan; XMP is an APP1 segment whose
// payload starts with the namespace URI and a NUL.
std::string jpegPacket(std::ifstream& f) {
  static const char kId[] = "http://ns.adobe.com/xap/1.0/";
  std::uint64_t pos = 2;
  for (int segments = 0; segments < 4096; ++segments) {
    unsigned char m[4];
    if (!readAt(f, pos, m, 4) || m[0] != 0xFF) return {};
    if (m[1] == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (m[1] == 0xDA || m[1] == 0xD9) return {};  // start of scan, end of image: no XMP before
    const std::size_t len = std::size_t(m[2]) << 8 | m[3];
    if (len < 2) return {};
    if (m[1] == 0xE1 && len - 2 > sizeof kId) {
      std::string payload(len - 2, '\0');
      if (!readAt(f, pos + 4, payload.data(), payload.size())) return {};
      if (payload.compare(0, sizeof kId, kId, sizeof kId) == 0) return payload.substr(sizeof kId);
    }
    pos += 2 + len;
  }
  return {};
}

// PNG: chunks after the 8-byte signature; XMP is an iTXt chunk with the keyword
// "XML:com.adobe.xmp", compression flag 0, then language tag and translated keyword (both
// NUL-terminated, usually empty), then the text.
std::string pngPacket(std::ifstream& f) {
  static const char kKey[] = "XML:com.adobe.xmp";
  std::uint64_t pos = 8;
  for (int chunks = 0; chunks < 1 << 20; ++chunks) {
    unsigned char h[8];
    if (!readAt(f, pos, h, 8)) return {};
    const std::uint32_t len = be32(h);
    if (std::memcmp(h + 4, "IEND", 4) == 0) return {};
    if (std::memcmp(h + 4, "iTXt", 4) == 0 && len > sizeof kKey + 4 && len < kScanLimit) {
      std::string data(len, '\0');
      if (!readAt(f, pos + 8, data.data(), len)) return {};
      if (data.compare(0, sizeof kKey, kKey, sizeof kKey) == 0) {
        std::size_t at = sizeof kKey;
        if (data[at] != 0) return {};  // compressed text: not written by the tools we know
        at += 2;                       // compression flag and method
        const std::size_t lang = data.find('\0', at);
        if (lang == std::string::npos) return {};
        const std::size_t translated = data.find('\0', lang + 1);
        if (translated == std::string::npos) return {};
        return data.substr(translated + 1);
      }
    }
    pos += 12 + std::uint64_t(len);
  }
  return {};
}

}  // namespace

std::string findXmpPacket(const std::string& bytes) {
  const std::size_t begin = bytes.find("<x:xmpmeta");
  if (begin == std::string::npos) return {};
  static const std::string kEnd = "</x:xmpmeta>";
  const std::size_t end = bytes.find(kEnd, begin);
  if (end == std::string::npos) return {};
  return bytes.substr(begin, end + kEnd.size() - begin);
}

std::string readXmpPacket(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  unsigned char magic[8] = {};
  if (!readAt(f, 0, magic, 8)) return {};
  if (magic[0] == 0xFF && magic[1] == 0xD8) return jpegPacket(f);
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (std::memcmp(magic, kPng, 8) == 0) return pngPacket(f);
  std::string head(kScanLimit, '\0');
  f.clear();
  f.seekg(0);
  f.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(f.gcount()));
  return findXmpPacket(head);
}

}  // namespace occ
