// occ info MAP: what an OCC map holds (layout, size, delta, pixel type, tiles and levels, memory,
// used fraction, luminance statistics and NaN/Inf/negative counts), as text or JSON. A tiled map
// answers from its headers and one coarse level, so any size takes a fraction of a second.
#include "engine/maps/convert.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "src/cli.hpp"
#include "src/cli_progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace {

// The statistics of a tiled map come from its finest level of at most this many texels (a 16384-
// wide cross map: level 3, 2056 x 1312), read in about a tenth of a second.
constexpr std::int64_t kStatsTexels = std::int64_t(4) << 20;

struct Args {
  std::string path;
  bool json = false;
  double memoryMiB = 1024;
};

int run(const Args& a);

occ::cli::Register reg{
    {"info", "Describe an OCC map (or an equirectangular EXR): layout, size, levels, statistics",
     [](CLI::App& app) {
       auto a = std::make_shared<Args>();
       app.add_option("MAP", a->path, "An OCC map file (or a plain 2:1 EXR)")->required();
       app.add_flag("--json", a->json, "Machine-readable output (one JSON object)");
       app.add_option("--memory", a->memoryMiB,
                      "Memory budget, MiB: a map that is not tiled is read whole "
                      "and must fit")
           ->check(CLI::Range(1.0, 1048576.0))
           ->capture_default_str();
       return [a] { return run(*a); };
     }}};

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += char(c);
    } else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += char(c);
    }
  }
  return o + "\"";
}

// JSON has no NaN or Inf: a map of only NaN texels has no luminance range.
std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// The photograph's metadata convert applied (docs/map-format.md): JSON members, or text lines.
// A partial panorama's covered region is a latlong box: its solid angle is
// hfov (sin(top) - sin(bottom)).
double coveredFraction(const occ::MapMetadata::Covered& c) {
  double yaw = c.yawTo - c.yawFrom;
  if (yaw <= 0) yaw += 360.0;
  return occ::degToRad(std::min(yaw, 360.0)) *
         (std::sin(occ::degToRad(c.pitchTo)) - std::sin(occ::degToRad(c.pitchFrom))) / occ::kFourPi;
}

std::string photoJson(const occ::MapMetadata& m) {
  std::string s = ", \"heading\": " + (m.headingDeg ? jsonNumber(*m.headingDeg) : "null") +
                  ", \"horizon_pitch\": " + jsonNumber(m.horizonPitchDeg) +
                  ", \"horizon_roll\": " + jsonNumber(m.horizonRollDeg) + ", \"covered\": ";
  if (!m.covered) return s + "null";
  const auto& c = *m.covered;
  return s + "{\"yaw\": [" + jsonNumber(c.yawFrom) + ", " + jsonNumber(c.yawTo) +
         "], \"pitch\": [" + jsonNumber(c.pitchFrom) + ", " + jsonNumber(c.pitchTo) +
         "], \"fraction\": " + jsonNumber(coveredFraction(c)) + "}";
}

void printPhoto(const occ::MapMetadata& m) {
  if (m.headingDeg)
    std::printf("  heading      %.6g deg (the compass heading of forward)\n", *m.headingDeg);
  if (m.horizonPitchDeg != 0 || m.horizonRollDeg != 0)
    std::printf("  horizon      levelled: the camera's pitch %.6g deg and roll %.6g deg undone\n",
                m.horizonPitchDeg, m.horizonRollDeg);
  if (m.covered) {
    const auto& c = *m.covered;
    const double f = coveredFraction(c);
    std::printf(
        "  covered      yaw %.6g .. %.6g deg, pitch %.6g .. %.6g deg of the photograph "
        "(%.1f %% of the sphere; the other %.1f %% is black, unused)\n",
        c.yawFrom, c.yawTo, c.pitchFrom, c.pitchTo, 100.0 * f, 100.0 * (1.0 - f));
  }
}

int run(const Args& a) {
  const std::string& path = a.path;
  const bool json = a.json;
  occ::cli::requireReadableFile(path);
  const occ::MapHeader header = occ::readMapHeader(path);
  const auto budget = std::int64_t(a.memoryMiB * double(1 << 20));
  const std::vector<occ::Layout> levels =
      header.tiled ? occ::levelLayouts(header.layout) : std::vector<occ::Layout>{header.layout};
  int statsLevel = 0;
  if (header.tiled)
    while (statsLevel + 1 < int(levels.size()) &&
           levels[std::size_t(statsLevel)].texelCount() > kStatsTexels)
      ++statsLevel;
  occ::EnvMap map;
  occ::MapStats s;
  {
    occ::cli::ProgressBar bar("info");  // a large map that is not tiled takes seconds to read
    if (header.tiled)
      map = occ::readLevel(*occ::openTileSource(path, budget), statsLevel, bar.stage(0.0, 0.45));
    else
      map = occ::readMap(path, budget, bar.stage(0.0, 0.45));  // then the statistics
    s = occ::mapStats(map);
  }
  const occ::Layout& l = header.layout;
  const occ::MapMetadata& meta = header.meta;
  const char* type = meta.pixelType == occ::PixelType::Half ? "half" : "float";
  const std::int64_t pixelBytes =
      l.texelCount() * 3 * (meta.pixelType == occ::PixelType::Half ? 2 : 4);
  std::error_code ec;
  const auto fileBytes = std::int64_t(std::filesystem::file_size(path, ec));
  const occ::Layout& sl = levels[std::size_t(statsLevel)];
  if (json) {
    std::string lv;
    for (const occ::Layout& x : levels) {
      char b[160];
      std::snprintf(b, sizeof b, "%s{\"width\": %d, \"height\": %d, \"delta\": %.17g}",
                    lv.empty() ? "" : ", ", x.width(), x.height(), x.delta());
      lv += b;
    }
    std::printf(
        "{\"file\": %s, \"occ_map\": %s, \"layout\": %s, \"width\": %d, \"height\": %d, "
        "\"delta\": %.17g, \"guard\": %d, \"pixel_type\": %s, \"format_version\": %d, "
        "\"tiled\": %s, \"tile_size\": %d, \"levels\": [%s], \"stats_level\": %d, "
        "\"stats_texels\": %lld, \"file_bytes\": %lld, "
        "\"source\": %s, \"created_by\": %s, \"texels\": %lld, \"used_texels\": %lld, "
        "\"used_fraction\": %.6f, \"solid_angle\": %.9g, \"memory_bytes\": %lld, "
        "\"pixel_bytes\": %lld, \"luminance\": {\"min\": %s, \"max\": %s, \"mean\": %s}, "
        "\"mean_rgb\": [%s, %s, %s], \"nan_texels\": %lld, \"inf_texels\": %lld, "
        "\"negative_texels\": %lld%s}\n",
        jsonString(path).c_str(), header.isOccMap ? "true" : "false",
        jsonString(std::string(l.name())).c_str(), l.width(), l.height(), l.delta(), l.guard(),
        jsonString(type).c_str(), meta.formatVersion, header.tiled ? "true" : "false",
        header.tileSize, lv.c_str(), statsLevel, (long long)s.texels, (long long)fileBytes,
        jsonString(meta.source).c_str(), jsonString(meta.createdBy).c_str(),
        (long long)l.texelCount(), (long long)s.usedTexels, s.usedFraction, s.solidAngle,
        (long long)header.bytesInMemory, (long long)pixelBytes, jsonNumber(s.minLuminance).c_str(),
        jsonNumber(s.maxLuminance).c_str(), jsonNumber(s.meanLuminance).c_str(),
        jsonNumber(s.meanRgb.x).c_str(), jsonNumber(s.meanRgb.y).c_str(),
        jsonNumber(s.meanRgb.z).c_str(), (long long)s.counts.nan, (long long)s.counts.inf,
        (long long)s.counts.negative, photoJson(meta).c_str());
    return 0;
  }
  std::printf("%s%s\n", path.c_str(), header.isOccMap ? "" : " (plain EXR, read as an equirectangular latlong map)");
  std::printf("  layout       %s\n", std::string(l.name()).c_str());
  std::printf("  size         %d x %d texels (guard band %d)\n", l.width(), l.height(), l.guard());
  std::printf("  delta        %.6g rad (%.4f deg; 2 pi / %.1f)\n", l.delta(), occ::radToDeg(l.delta()),
              occ::kTwoPi / l.delta());
  std::printf("  pixel type   %s\n", type);
  if (header.tiled) {
    std::printf("  tiled        %d x %d tiles, %d level%s:", header.tileSize, header.tileSize,
                header.levels, header.levels == 1 ? "" : "s");
    for (std::size_t k = 0; k < levels.size(); ++k)
      std::printf("%s %d x %d", k ? "," : "", levels[k].width(), levels[k].height());
    std::printf("\n");
  } else {
    std::printf("  tiled        no (a scanline file, read whole)\n");
  }
  std::printf(
      "  memory       %.1f MiB as float RGB (%.1f MiB of %s pixels before compression; file %.1f "
      "MiB)\n",
      double(header.bytesInMemory) / (1 << 20), double(pixelBytes) / (1 << 20), type,
      double(fileBytes) / (1 << 20));
  if (header.tiled)
    std::printf("  statistics   from level %d (%d x %d texels)\n", statsLevel, sl.width(),
                sl.height());
  std::printf("  used         %lld of %lld texels (%.1f %%), %.6f sr\n", (long long)s.usedTexels,
              (long long)s.texels, 100.0 * s.usedFraction, s.solidAngle);
  std::printf("  luminance    min %.6g, max %.6g, mean %.6g (weighted by solid angle)\n", s.minLuminance,
              s.maxLuminance, s.meanLuminance);
  std::printf("  mean RGB     %.6g %.6g %.6g\n", s.meanRgb.x, s.meanRgb.y, s.meanRgb.z);
  std::printf("  bad texels   %lld NaN, %lld Inf, %lld negative\n", (long long)s.counts.nan,
              (long long)s.counts.inf, (long long)s.counts.negative);
  printPhoto(meta);
  if (!meta.source.empty() || !meta.createdBy.empty())
    std::printf("  source       %s%s%s\n", meta.source.c_str(),
                meta.createdBy.empty() ? "" : ", by ", meta.createdBy.c_str());
  return 0;
}

}  // namespace
