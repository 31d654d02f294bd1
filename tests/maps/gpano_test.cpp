// GPano fields of Photo Sphere XMP: both XML forms, any prefix, the crop as angles (also for a
// resized image), and every malformed, missing or contradictory field a warning with the
// default, never a failure.
#include "engine/maps/gpano.hpp"
#include "engine/io/image.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace occ {
namespace {

std::string packet(const std::string& description, const std::string& prefix = "GPano") {
  return "<x:xmpmeta xmlns:x=\"adobe:ns:meta/\"><rdf:RDF "
         "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\"><rdf:Description "
         "rdf:about=\"\" xmlns:" +
         prefix + "=\"http://ns.google.com/photos/1.0/panorama/\" " + description +
         "</rdf:Description></rdf:RDF></x:xmpmeta>";
}

TEST(GPano, AttributeFormPose) {
  const PhotoPose p =
      parseGPano(packet("GPano:PoseHeadingDegrees=\"370.5\" "
                        "GPano:PosePitchDegrees='-3.25' GPano:PoseRollDegrees=\"+1.5\">"),
                 4096, 2048);
  ASSERT_TRUE(p.headingDeg && p.pitchDeg && p.rollDeg);
  EXPECT_DOUBLE_EQ(*p.headingDeg, 10.5);  // wrapped into [0, 360)
  EXPECT_DOUBLE_EQ(*p.pitchDeg, -3.25);
  EXPECT_DOUBLE_EQ(*p.rollDeg, 1.5);
  EXPECT_FALSE(p.crop);
  EXPECT_TRUE(p.warnings.empty());
}

TEST(GPano, ElementFormAndAnotherPrefix) {
  const PhotoPose p = parseGPano(packet("><pano:PoseHeadingDegrees> 270 </pano:PoseHeadingDegrees>"
                                        "<pano:PoseHeadingDegreesX>5</pano:PoseHeadingDegreesX>"
                                        "<GPano:PosePitchDegrees>7</GPano:PosePitchDegrees>",
                                        "pano"),
                                 4096, 2048);
  ASSERT_TRUE(p.headingDeg);
  EXPECT_DOUBLE_EQ(*p.headingDeg, 270.0);
  EXPECT_FALSE(p.pitchDeg) << "GPano: is not the prefix this packet binds";
}

TEST(GPano, CroppedAreaBecomesAnglesAroundTheCanvasCentre) {
  // A 180 x 90 degree image whose top-left corner is 1/4 across and 1/8 down the canvas.
  const PhotoPose p = parseGPano(packet("GPano:FullPanoWidthPixels=\"8000\" "
                                        "GPano:FullPanoHeightPixels=\"4000\" "
                                        "GPano:CroppedAreaImageWidthPixels=\"4000\" "
                                        "GPano:CroppedAreaImageHeightPixels=\"2000\" "
                                        "GPano:CroppedAreaLeftPixels=\"2000\" "
                                        "GPano:CroppedAreaTopPixels=\"500\">"),
                                 1000, 500);  // resized to a quarter after the metadata was written
  ASSERT_TRUE(p.crop);
  EXPECT_DOUBLE_EQ(p.crop->hfovDeg, 180.0);
  EXPECT_DOUBLE_EQ(p.crop->vfovDeg, 90.0);
  EXPECT_DOUBLE_EQ(p.crop->centreYawDeg, 0.0);
  EXPECT_DOUBLE_EQ(p.crop->centrePitchDeg, 22.5);  // centre row 1500 of 4000: 22.5 deg up
  EXPECT_TRUE(p.warnings.empty());
}

TEST(GPano, OffCentreCropToTheRight) {
  const PhotoPose p = parseGPano(packet("GPano:FullPanoWidthPixels=\"3600\" "
                                        "GPano:FullPanoHeightPixels=\"1800\" "
                                        "GPano:CroppedAreaImageWidthPixels=\"900\" "
                                        "GPano:CroppedAreaImageHeightPixels=\"1800\" "
                                        "GPano:CroppedAreaLeftPixels=\"2700\" "
                                        "GPano:CroppedAreaTopPixels=\"0\">"),
                                 900, 1800);
  ASSERT_TRUE(p.crop);
  EXPECT_DOUBLE_EQ(p.crop->hfovDeg, 90.0);
  EXPECT_DOUBLE_EQ(p.crop->vfovDeg, 180.0);
  EXPECT_DOUBLE_EQ(p.crop->centreYawDeg, 135.0);
  EXPECT_DOUBLE_EQ(p.crop->centrePitchDeg, 0.0);
}

TEST(GPano, AWholeCanvasIsNoCrop) {
  const PhotoPose p = parseGPano(packet("GPano:FullPanoWidthPixels=\"4096\" "
                                        "GPano:FullPanoHeightPixels=\"2048\" "
                                        "GPano:CroppedAreaImageWidthPixels=\"4096\" "
                                        "GPano:CroppedAreaImageHeightPixels=\"2048\" "
                                        "GPano:CroppedAreaLeftPixels=\"0\" "
                                        "GPano:CroppedAreaTopPixels=\"0\">"),
                                 4096, 2048);
  EXPECT_FALSE(p.crop);
  EXPECT_TRUE(p.warnings.empty());
  EXPECT_TRUE(p.empty());
}

TEST(GPano, MalformedFieldsWarnAndKeepTheDefault) {
  const PhotoPose p = parseGPano(packet("GPano:PoseHeadingDegrees=\"north\" "
                                        "GPano:PosePitchDegrees=\"95\" "
                                        "GPano:PoseRollDegrees=\"nan\" "
                                        "GPano:FullPanoWidthPixels=\"8000\">"),
                                 4096, 2048);
  EXPECT_TRUE(p.empty());
  ASSERT_EQ(p.warnings.size(), 4u);
  EXPECT_EQ(p.warnings[0], "GPano:PoseHeadingDegrees: \"north\" is not a number; ignored");
  EXPECT_EQ(p.warnings[1], "GPano:PosePitchDegrees: 95 is outside [-90, 90]; ignored");
  EXPECT_EQ(p.warnings[2], "GPano:PoseRollDegrees: \"nan\" is not a number; ignored");
  EXPECT_NE(p.warnings[3].find("the full and cropped sizes are all needed"), std::string::npos);
}

TEST(GPano, ContradictoryCropsAreIgnored) {
  const std::string tooWide = packet(
      "GPano:FullPanoWidthPixels=\"1000\" "
      "GPano:FullPanoHeightPixels=\"500\" "
      "GPano:CroppedAreaImageWidthPixels=\"800\" "
      "GPano:CroppedAreaImageHeightPixels=\"400\" "
      "GPano:CroppedAreaLeftPixels=\"300\" "
      "GPano:CroppedAreaTopPixels=\"0\">");
  PhotoPose p = parseGPano(tooWide, 800, 400);
  EXPECT_FALSE(p.crop);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_NE(p.warnings[0].find("does not fit"), std::string::npos);
  // The image's aspect is not the cropped area's.
  const std::string fine = packet(
      "GPano:FullPanoWidthPixels=\"1000\" "
      "GPano:FullPanoHeightPixels=\"500\" "
      "GPano:CroppedAreaImageWidthPixels=\"500\" "
      "GPano:CroppedAreaImageHeightPixels=\"250\" "
      "GPano:CroppedAreaLeftPixels=\"0\" "
      "GPano:CroppedAreaTopPixels=\"0\">");
  EXPECT_TRUE(parseGPano(fine, 500, 250).crop);
  p = parseGPano(fine, 500, 400);
  EXPECT_FALSE(p.crop);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_NE(p.warnings[0].find("aspect"), std::string::npos);
}

TEST(GPano, OtherProjectionsVoidEveryField) {
  const PhotoPose p = parseGPano(packet("GPano:ProjectionType=\"cylindrical\" "
                                        "GPano:PoseHeadingDegrees=\"90\">"),
                                 4096, 2048);
  EXPECT_TRUE(p.empty());
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_NE(p.warnings[0].find("cylindrical"), std::string::npos);
}

TEST(GPano, GarbageNeverThrows) {
  for (const std::string& s :
       {std::string(""), std::string("GPano:"), std::string("<GPano:PoseHeadingDegrees>"),
        std::string("GPano:PoseHeadingDegrees="), std::string("GPano:PoseHeadingDegrees=\"1"),
        std::string("xmlns:=\"http://ns.google.com/photos/1.0/panorama/\""),
        std::string("<GPano:FullPanoWidthPixels>1e400</GPano:FullPanoWidthPixels>")}) {
    EXPECT_NO_THROW(parseGPano(s, 10, 5)) << s;
    EXPECT_FALSE(parseGPano(s, 10, 5).headingDeg) << s;
  }
}

TEST(GPano, ReadFromAJpegWrittenWithOpenImageIOsMetadata) {
  const auto dir = std::filesystem::path(OCC_TEST_TMP) / "maps";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "gpano_pose.jpg").string();
  const std::vector<std::uint8_t> px(64 * 32 * 3, 100);
  writeImage(path, 64, 32, 3, px.data(), {},
             {{"GPano:ProjectionType", "equirectangular"},
              {"GPano:PoseHeadingDegrees", "123.5"},
              {"GPano:PoseRollDegrees", "2"}});
  const PhotoPose p = readPhotoPose(path, 64, 32);
  ASSERT_TRUE(p.headingDeg && p.rollDeg);
  EXPECT_DOUBLE_EQ(*p.headingDeg, 123.5);
  EXPECT_DOUBLE_EQ(*p.rollDeg, 2.0);
  EXPECT_FALSE(p.pitchDeg);
  EXPECT_TRUE(p.warnings.empty());
}

}  // namespace
}  // namespace occ
