// The tour file's parser, shared by its two source files: tour_yaml.cpp reads each block
// (view, limits, transition, panorama, convert, hotspot, node) into the Raw values below, every
// field optional so that `defaults:` and a node merge key by key; tour_load.cpp checks what
// needs the whole file (ids, targets, maps, the start) and resolves the final Tour. Internal to
// engine/tour.
#pragma once

#include "engine/tour/tour.hpp"
#include "engine/diag/suggest.hpp"
#include "engine/diag/yaml_checker.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace occ::tour_detail {

struct RawView {
  std::optional<double> yaw, pitch, fov;
  SourceMark mark;
};
struct RawLimits {
  std::optional<std::pair<double, double>> yaw, pitch, fov;
};
struct RawTransition {
  std::optional<TransitionType> type;
  std::optional<double> duration;
};
struct RawConvert {
  std::optional<LayoutKind> layout;
  // width and delta are one setting (the resolution): whichever a block gives wins over the
  // other in the block it inherits from.
  std::optional<int> width;
  std::optional<double> delta;
  std::optional<std::optional<PixelType>> pixelType;  // set: inner nullopt is "auto"
  SourceMark mark;
  bool given = false;
};
struct RawCommon {
  RawView view;
  RawLimits limits;
  RawTransition transition;
  RawConvert convert;
  std::optional<double> exposure;
  std::optional<Autorotate> autorotate;
  SourceMark viewMark;
};

struct RawHotspot {
  Hotspot h;
  std::optional<double> yaw, pitch;
  bool yawKey = false, pitchKey = false;  // present in the file (valid or not)
  RawTransition transition;
  bool hasTarget = false;
};

struct RawNode {
  TourNode n;
  SourceMark northMark;  // of `north: map`
  RawCommon common;
  std::vector<RawHotspot> hotspots;
  bool hasId = false;
};

class Parser : public YamlChecker {
 public:
  Parser(std::string file, TourLoadOptions options)
      : YamlChecker(std::move(file)), options_(options) {}

  // tour_yaml.cpp: one block each.
  std::optional<std::pair<double, double>> pair(const YAML::Node& n, const std::string& what);
  RawView view(const YAML::Node& n, const std::string& where);
  RawLimits limits(const YAML::Node& n, const std::string& where);
  RawTransition transition(const YAML::Node& n, const std::string& where);
  RawConvert convert(const YAML::Node& n, const std::string& where);
  std::optional<Autorotate> autorotate(const YAML::Node& n, const std::string& where);
  std::optional<PanoramaSource> panorama(const YAML::Node& n, const std::string& where,
                                         const std::filesystem::path& dir);
  // The keys `defaults:` and a node share (view, limits, transition, convert, exposure,
  // autorotate); false when `e` is none of them.
  bool common(const Entry& e, RawCommon& c, const std::string& where);
  RawHotspot hotspot(const YAML::Node& n, const std::string& where);
  RawNode node(const YAML::Node& n, const std::string& where, const std::filesystem::path& dir);

  // tour_load.cpp: the whole file.
  void resolveCommon(RawNode& r, const RawCommon& d, const std::string& where);
  void resolveMap(RawNode& r, const std::filesystem::path& dir, const std::string& where);
  Tour tour(const YAML::Node& root, const std::filesystem::path& dir);

 private:
  TourLoadOptions options_;
};

// The keys of `defaults:` and of a node (docs/tour-format.md).
inline const std::vector<std::string> kCommonKeys = {"view",    "limits",   "transition",
                                                     "convert", "exposure", "autorotate"};

}  // namespace occ::tour_detail
