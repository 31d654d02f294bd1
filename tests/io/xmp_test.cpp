// Finding the XMP packet of JPEG and PNG files (written here, with OpenImageIO's metadata and
// with chunks made by hand), and of any other file by scanning; files without one, or broken
// where it should be, give an empty packet.
#include "engine/io/xmp.hpp"
#include "engine/io/image.hpp"

#include "tests/io/io_test_util.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace occ {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  return test::ioTmp(name);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

void writeGrey(const std::string& path, const ImageAttributes& attrs = {}) {
  const std::vector<std::uint8_t> px(16 * 8 * 3, 128);
  writeImage(path, 16, 8, 3, px.data(), {}, attrs);
}

const char* kPacket =
    "<x:xmpmeta xmlns:x=\"adobe:ns:meta/\"><rdf:RDF "
    "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\"><rdf:Description "
    "xmlns:GPano=\"http://ns.google.com/photos/1.0/panorama/\" "
    "GPano:PoseHeadingDegrees=\"42.5\"/></rdf:RDF></x:xmpmeta>";

TEST(Xmp, JpegWrittenWithGPanoAttributesCarriesThemInItsPacket) {
  const std::string path = tmp("gpano.jpg");
  writeGrey(path,
            {{"GPano:PoseHeadingDegrees", "42.5"}, {"GPano:ProjectionType", "equirectangular"}});
  const std::string xmp = readXmpPacket(path);
  EXPECT_NE(xmp.find("GPano:PoseHeadingDegrees=\"42.5\""), std::string::npos) << xmp;
  EXPECT_NE(xmp.find("GPano:ProjectionType=\"equirectangular\""), std::string::npos) << xmp;
}

TEST(Xmp, JpegWithoutMetadataHasNoPacket) {
  const std::string path = tmp("plain.jpg");
  writeGrey(path);
  EXPECT_EQ(readXmpPacket(path), "");
}

// A JPEG whose APP1 segment claims more bytes than the file has.
TEST(Xmp, TruncatedJpegSegmentGivesNoPacket) {
  const std::string path = tmp("gpano_cut.jpg");
  writeGrey(path, {{"GPano:PoseHeadingDegrees", "42.5"}});
  std::string bytes = slurp(path);
  const std::size_t at = bytes.find("http://ns.adobe.com/xap/1.0/");
  ASSERT_NE(at, std::string::npos);
  spit(path, bytes.substr(0, at + 40));
  EXPECT_EQ(readXmpPacket(path), "");
}

std::uint32_t crc32(const std::string& s) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

std::string be32(std::uint32_t v) {
  return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

// A PNG with an iTXt chunk inserted after IHDR, as exiftool and camera apps write it.
std::string pngWithXmp(const std::string& plainPng, const std::string& packet, bool compressed) {
  std::string data = "XML:com.adobe.xmp";
  data += '\0';
  data += compressed ? '\1' : '\0';
  data += '\0';  // compression method
  data += '\0';  // language tag
  data += '\0';  // translated keyword
  data += packet;
  const std::string typed = "iTXt" + data;
  const std::string chunk = be32(std::uint32_t(data.size())) + typed + be32(crc32(typed));
  const std::size_t afterIhdr = 8 + 8 + 13 + 4;
  return plainPng.substr(0, afterIhdr) + chunk + plainPng.substr(afterIhdr);
}

TEST(Xmp, PngITxtChunkIsFound) {
  const std::string plain = tmp("plain.png");
  writeGrey(plain);
  ASSERT_EQ(readXmpPacket(plain), "");
  const std::string path = tmp("gpano.png");
  spit(path, pngWithXmp(slurp(plain), kPacket, false));
  EXPECT_EQ(readXmpPacket(path), kPacket);
  // The image still reads.
  EXPECT_EQ(ImageReader(path).info().width, 16);
}

TEST(Xmp, CompressedPngTextIsNotDecodedAndGivesNoPacket) {
  const std::string plain = tmp("plain2.png");
  writeGrey(plain);
  const std::string path = tmp("gpano_z.png");
  spit(path, pngWithXmp(slurp(plain), kPacket, true));
  EXPECT_EQ(readXmpPacket(path), "");
}

TEST(Xmp, OtherFilesAreScannedForAPacket) {
  const std::string path = tmp("blob.bin");
  spit(path, std::string("II*\0junk", 8) + kPacket + "more junk");
  EXPECT_EQ(readXmpPacket(path), kPacket);
  EXPECT_EQ(findXmpPacket(std::string("<x:xmpmeta unterminated")), "");
}

TEST(Xmp, MissingOrTinyFilesGiveNoPacket) {
  EXPECT_EQ(readXmpPacket(tmp("does_not_exist.jpg")), "");
  const std::string path = tmp("tiny.jpg");
  spit(path, "\xFF\xD8");
  EXPECT_EQ(readXmpPacket(path), "");
}

}  // namespace
}  // namespace occ
