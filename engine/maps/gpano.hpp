// Google's Photo Sphere XMP fields (namespace http://ns.google.com/photos/1.0/panorama/, prefix
// usually GPano), as 360 cameras and phone apps write them: the pose of the camera and, for a
// partial panorama, where the image sits in the full equirectangular canvas.
// https://developers.google.com/streetview/spherical-metadata
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace occ {

struct PhotoPose {
  // Compass heading of the full panorama's centre column, degrees east of north, in [0, 360).
  std::optional<double> headingDeg;
  // The camera's pitch (up positive, [-90, 90]) and roll ([-180, 180]) when the image was taken:
  // a converter levels the panorama by undoing them.
  std::optional<double> pitchDeg, rollDeg;
  // A cropped-area panorama: the image covers hfov x vfov degrees of the sphere, centred at yaw
  // centreYaw (right of the full canvas's centre column, positive) and pitch centrePitch (up).
  struct Crop {
    double hfovDeg = 360, vfovDeg = 180, centreYawDeg = 0, centrePitchDeg = 0;
  };
  std::optional<Crop> crop;
  // One line each for fields that were present but unusable (then ignored, the default kept):
  // "GPano:PosePitchDegrees: \"abc\" is not a number".
  std::vector<std::string> warnings;

  bool empty() const { return !headingDeg && !pitchDeg && !rollDeg && !crop; }
};

// The GPano fields of an XMP packet (attribute form `GPano:Field="v"` or element form
// `<GPano:Field>v</GPano:Field>`, under whatever prefix the packet binds to the namespace).
// imageWidth and imageHeight are the image's own size: the crop's pixel counts are scaled to it
// when the image was resized after the metadata was written. Never throws: malformed, missing or
// contradictory fields give a warning and the default. A ProjectionType other than
// equirectangular makes every field void (with a warning).
PhotoPose parseGPano(std::string_view xmp, int imageWidth, int imageHeight);

// readXmpPacket (engine/io/xmp.hpp) then parseGPano; empty when the file has no packet.
PhotoPose readPhotoPose(const std::string& path, int imageWidth, int imageHeight);

// The same with the image's size from its header: empty (no warning) for an OCC map, a file
// without a packet or an image whose header does not read (reading it then says why).
PhotoPose readPhotoPose(const std::string& path);

// A pose with the values given (a command's --heading, --horizon-pitch, --horizon-roll) in place
// of the photograph's own.
struct PoseOverrides {
  std::optional<double> headingDeg, pitchDeg, rollDeg;
};
PhotoPose withOverrides(PhotoPose pose, const PoseOverrides& overrides);

}  // namespace occ
