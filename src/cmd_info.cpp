// occ info MAP: what an OCC map holds (layout, size, delta, pixel type, memory, used fraction,
// luminance statistics and NaN/Inf/negative counts), as text or JSON.
#include "engine/maps/convert.hpp"
#include "src/cli.hpp"
#include "src/cli_progress.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace {

int run(const std::string& path, bool json);

occ::cli::Register reg{{"info", "Describe an OCC map (or an equirectangular EXR): layout, size, statistics",
                        [](CLI::App& app) {
                          auto path = std::make_shared<std::string>();
                          auto json = std::make_shared<bool>(false);
                          app.add_option("MAP", *path, "An OCC map file (or a plain 2:1 EXR)")->required();
                          app.add_flag("--json", *json, "Machine-readable output (one JSON object)");
                          return [=] { return run(*path, *json); };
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

int run(const std::string& path, bool json) {
  occ::cli::requireReadableFile(path);
  const occ::MapHeader header = occ::readMapHeader(path);
  occ::EnvMap map;
  occ::MapStats s;
  {
    occ::cli::ProgressBar bar("info");  // a large map takes seconds to read
    map = occ::readMap(path, occ::kDefaultMaxMapBytes, bar.stage(0.0, 0.45));  // then the statistics
    s = occ::mapStats(map);
  }
  const occ::Layout& l = map.layout;
  const char* type = map.meta.pixelType == occ::PixelType::Half ? "half" : "float";
  const std::int64_t fileBytes = l.texelCount() * 3 * (map.meta.pixelType == occ::PixelType::Half ? 2 : 4);
  if (json) {
    std::printf(
        "{\"file\": %s, \"occ_map\": %s, \"layout\": %s, \"width\": %d, \"height\": %d, "
        "\"delta\": %.17g, \"guard\": %d, \"pixel_type\": %s, \"format_version\": %d, "
        "\"source\": %s, \"created_by\": %s, \"texels\": %lld, \"used_texels\": %lld, "
        "\"used_fraction\": %.6f, \"solid_angle\": %.9g, \"memory_bytes\": %lld, "
        "\"pixel_bytes\": %lld, \"luminance\": {\"min\": %s, \"max\": %s, \"mean\": %s}, "
        "\"mean_rgb\": [%s, %s, %s], \"nan_texels\": %lld, \"inf_texels\": %lld, "
        "\"negative_texels\": %lld}\n",
        jsonString(path).c_str(), header.isOccMap ? "true" : "false",
        jsonString(std::string(l.name())).c_str(), l.width(), l.height(), l.delta(), l.guard(),
        jsonString(type).c_str(), map.meta.formatVersion, jsonString(map.meta.source).c_str(),
        jsonString(map.meta.createdBy).c_str(), (long long)s.texels, (long long)s.usedTexels,
        s.usedFraction, s.solidAngle, (long long)header.bytesInMemory, (long long)fileBytes,
        jsonNumber(s.minLuminance).c_str(), jsonNumber(s.maxLuminance).c_str(),
        jsonNumber(s.meanLuminance).c_str(), jsonNumber(s.meanRgb.x).c_str(),
        jsonNumber(s.meanRgb.y).c_str(), jsonNumber(s.meanRgb.z).c_str(), (long long)s.counts.nan,
        (long long)s.counts.inf, (long long)s.counts.negative);
    return 0;
  }
  std::printf("%s%s\n", path.c_str(), header.isOccMap ? "" : " (plain EXR, read as an equirectangular latlong map)");
  std::printf("  layout       %s\n", std::string(l.name()).c_str());
  std::printf("  size         %d x %d texels (guard band %d)\n", l.width(), l.height(), l.guard());
  std::printf("  delta        %.6g rad (%.4f deg; 2 pi / %.1f)\n", l.delta(), occ::radToDeg(l.delta()),
              occ::kTwoPi / l.delta());
  std::printf("  pixel type   %s\n", type);
  std::printf("  memory       %.1f MiB as float RGB (%.1f MiB of %s pixels before compression)\n",
              double(header.bytesInMemory) / (1 << 20), double(fileBytes) / (1 << 20), type);
  std::printf("  used         %lld of %lld texels (%.1f %%), %.6f sr\n", (long long)s.usedTexels,
              (long long)s.texels, 100.0 * s.usedFraction, s.solidAngle);
  std::printf("  luminance    min %.6g, max %.6g, mean %.6g (weighted by solid angle)\n", s.minLuminance,
              s.maxLuminance, s.meanLuminance);
  std::printf("  mean RGB     %.6g %.6g %.6g\n", s.meanRgb.x, s.meanRgb.y, s.meanRgb.z);
  std::printf("  bad texels   %lld NaN, %lld Inf, %lld negative\n", (long long)s.counts.nan,
              (long long)s.counts.inf, (long long)s.counts.negative);
  if (!map.meta.source.empty() || !map.meta.createdBy.empty())
    std::printf("  source       %s%s%s\n", map.meta.source.c_str(), map.meta.createdBy.empty() ? "" : ", by ",
                map.meta.createdBy.c_str());
  return 0;
}

}  // namespace
