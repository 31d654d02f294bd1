#include "engine/maps/gpano.hpp"

#include "engine/diag/format.hpp"
#include "engine/io/xmp.hpp"
#include "engine/maps/cube_input.hpp"
#include "engine/maps/map_file.hpp"

#include <charconv>
#include <cmath>
#include <map>

namespace occ {

namespace {

constexpr std::string_view kNamespace = "http://ns.google.com/photos/1.0/panorama/";

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// The prefix the packet binds to GPano's namespace (xmlns:P="..."), GPano when none is bound.
std::string gpanoPrefix(std::string_view xmp) {
  for (std::size_t at = xmp.find(kNamespace); at != std::string_view::npos;
       at = xmp.find(kNamespace, at + 1)) {
    const std::size_t eq = xmp.rfind('=', at);
    const std::size_t colon = xmp.rfind("xmlns:", at);
    if (eq == std::string_view::npos || colon == std::string_view::npos || colon > eq) continue;
    const std::string_view name = trim(xmp.substr(colon + 6, eq - colon - 6));
    if (!name.empty()) return std::string(name);
  }
  return "GPano";
}

// Every PREFIX:Name field with its raw text, in both of XMP's forms.
std::map<std::string, std::string> gpanoFields(std::string_view xmp) {
  const std::string prefix = gpanoPrefix(xmp) + ":";
  std::map<std::string, std::string> out;
  for (std::size_t at = xmp.find(prefix); at != std::string_view::npos;
       at = xmp.find(prefix, at + 1)) {
    if (at > 0 && (std::isalnum(static_cast<unsigned char>(xmp[at - 1])) || xmp[at - 1] == ':'))
      continue;  // part of a longer name
    std::size_t end = at + prefix.size();
    while (end < xmp.size() && std::isalnum(static_cast<unsigned char>(xmp[end]))) ++end;
    const std::string name(xmp.substr(at + prefix.size(), end - at - prefix.size()));
    if (name.empty()) continue;
    const bool element = at > 0 && xmp[at - 1] == '<';
    std::size_t k = end;
    while (k < xmp.size() && std::isspace(static_cast<unsigned char>(xmp[k]))) ++k;
    if (element) {
      if (k >= xmp.size() || xmp[k] != '>') continue;
      const std::size_t close = xmp.find("</" + prefix + name, k);
      if (close == std::string_view::npos) continue;
      out.emplace(name, std::string(trim(xmp.substr(k + 1, close - k - 1))));
    } else {
      if (k >= xmp.size() || xmp[k] != '=') continue;
      ++k;
      while (k < xmp.size() && std::isspace(static_cast<unsigned char>(xmp[k]))) ++k;
      if (k >= xmp.size() || (xmp[k] != '"' && xmp[k] != '\'')) continue;
      const std::size_t close = xmp.find(xmp[k], k + 1);
      if (close == std::string_view::npos) continue;
      out.emplace(name, std::string(trim(xmp.substr(k + 1, close - k - 1))));
    }
  }
  return out;
}

class Reader {
 public:
  Reader(std::map<std::string, std::string> fields, std::vector<std::string>& warnings)
      : fields_(std::move(fields)), warnings_(warnings) {}

  bool has(const std::string& name) const { return fields_.count(name) != 0; }
  const std::string* text(const std::string& name) const {
    const auto it = fields_.find(name);
    return it == fields_.end() ? nullptr : &it->second;
  }

  // The field as a finite number within [lo, hi]; a warning and nothing otherwise.
  std::optional<double> number(const std::string& name, double lo, double hi) {
    const std::string* t = text(name);
    if (!t) return std::nullopt;
    double v = 0;
    const char* first = t->data();
    const char* last = first + t->size();
    if (first != last && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr != last || !std::isfinite(v)) {
      warn(name, "\"" + *t + "\" is not a number");
      return std::nullopt;
    }
    if (v < lo || v > hi) {
      warn(name, *t + " is outside [" + formatNumber(lo, 6) + ", " + formatNumber(hi, 6) + "]");
      return std::nullopt;
    }
    return v;
  }

  void warn(const std::string& name, const std::string& what) {
    warnings_.push_back("GPano:" + name + ": " + what + "; ignored");
  }

 private:
  std::map<std::string, std::string> fields_;
  std::vector<std::string>& warnings_;
};

constexpr double kMaxPixels = 1e7;

// A compass heading wrapped into [0, 360).
double wrapHeading(double deg) {
  const double v = std::fmod(deg, 360.0);
  return v < 0 ? v + 360.0 : v;
}

std::optional<PhotoPose::Crop> readCrop(Reader& r, int imageW, int imageH) {
  static const char* kNames[] = {"FullPanoWidthPixels",         "FullPanoHeightPixels",
                                 "CroppedAreaImageWidthPixels", "CroppedAreaImageHeightPixels",
                                 "CroppedAreaLeftPixels",       "CroppedAreaTopPixels"};
  bool any = false;
  for (const char* n : kNames) any = any || r.has(n);
  if (!any) return std::nullopt;
  const auto fullW = r.number(kNames[0], 1, kMaxPixels), fullH = r.number(kNames[1], 1, kMaxPixels);
  const auto w = r.number(kNames[2], 1, kMaxPixels), h = r.number(kNames[3], 1, kMaxPixels);
  const auto left = r.number(kNames[4], 0, kMaxPixels), top = r.number(kNames[5], 0, kMaxPixels);
  if (!fullW || !fullH || !w || !h) {
    r.warn("CroppedArea", "the full and cropped sizes are all needed; the image is taken as it is");
    return std::nullopt;
  }
  if (*w > *fullW || *h > *fullH || left.value_or(0) + *w > *fullW + 0.5 ||
      top.value_or(0) + *h > *fullH + 0.5) {
    r.warn("CroppedArea", "the cropped area does not fit in the full panorama");
    return std::nullopt;
  }
  // The image may have been resized after the metadata was written: only the ratios count, and
  // they must agree with the image's own aspect to 1 %.
  if (imageW > 0 && imageH > 0 &&
      std::abs((double(imageW) / double(imageH)) / (*w / *h) - 1.0) > 0.01) {
    r.warn("CroppedAreaImageWidthPixels", "the cropped area's aspect differs from the image's (" +
                                              std::to_string(imageW) + " x " +
                                              std::to_string(imageH) + ")");
    return std::nullopt;
  }
  PhotoPose::Crop c;
  c.hfovDeg = 360.0 * *w / *fullW;
  c.vfovDeg = 180.0 * *h / *fullH;
  // GPano's full canvas is an equirectangular image whose centre column is the pose's heading.
  const double cx = left.value_or(0) + 0.5 * *w, cy = top.value_or(0) + 0.5 * *h;
  c.centreYawDeg = 360.0 * (cx / *fullW - 0.5);
  c.centrePitchDeg = 180.0 * (0.5 - cy / *fullH);
  if (!left && *w < *fullW) r.warn("CroppedAreaLeftPixels", "missing; 0 assumed");
  if (!top && *h < *fullH) r.warn("CroppedAreaTopPixels", "missing; 0 assumed");
  const bool whole = std::abs(c.hfovDeg - 360.0) < 1e-9 && std::abs(c.vfovDeg - 180.0) < 1e-9;
  if (whole) return std::nullopt;
  return c;
}

}  // namespace

PhotoPose parseGPano(std::string_view xmp, int imageW, int imageH) {
  PhotoPose pose;
  Reader r(gpanoFields(xmp), pose.warnings);
  if (const std::string* type = r.text("ProjectionType"); type && *type != "equirectangular") {
    r.warn("ProjectionType", "\"" + *type + "\" is not equirectangular: no GPano field applies");
    return pose;
  }
  if (const auto h = r.number("PoseHeadingDegrees", -1e6, 1e6)) pose.headingDeg = wrapHeading(*h);
  pose.pitchDeg = r.number("PosePitchDegrees", -90, 90);
  pose.rollDeg = r.number("PoseRollDegrees", -180, 180);
  pose.crop = readCrop(r, imageW, imageH);
  return pose;
}

PhotoPose readPhotoPose(const std::string& path, int imageW, int imageH) {
  const std::string xmp = readXmpPacket(path);
  if (xmp.empty()) return {};
  return parseGPano(xmp, imageW, imageH);
}

PhotoPose readPhotoPose(const std::string& path) {
  if (isOccMapFile(path)) return {};
  try {
    const auto [w, h] = imageDimensions(path);
    return readPhotoPose(path, w, h);
  } catch (const std::exception&) {
    return {};
  }
}

PhotoPose withOverrides(PhotoPose pose, const PoseOverrides& o) {
  if (o.headingDeg) pose.headingDeg = wrapHeading(*o.headingDeg);
  if (o.pitchDeg) pose.pitchDeg = o.pitchDeg;
  if (o.rollDeg) pose.rollDeg = o.rollDeg;
  return pose;
}

}  // namespace occ
