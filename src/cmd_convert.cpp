// occ convert IN OUT: an equirectangular image (any format OpenImageIO reads) or an OCC map of any
// layout, into a tiled multi-resolution OCC map file of any layout (docs/map-format.md).
#include "engine/diag/format.hpp"
#include "engine/io/path.hpp"
#include "engine/maps/convert.hpp"
#include "engine/maps/cube_input.hpp"
#include "engine/maps/gpano.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/maps/tiled_map_writer.hpp"
#include "src/cli.hpp"
#include "src/cli_progress.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace {

struct Options {
  std::string in, out;
  std::vector<std::string> cube;  // --cube: front, right, back, left, up, down
  std::string layout = "cross";
  double delta = 0;
  int width = 0;
  int tile = occ::kDefaultTileSize;
  int guard = occ::kRenderGuard;
  std::string pixelType = "auto";
  std::string negatives = "keep";
  double hfov = 0, vfov = 0;
  double memoryMiB = 1024, maxMemoryGiB = 0;
  bool timing = false, check = false;
  std::string filter = occ::resampleFilterName(occ::kDefaultResampleFilter);
  std::optional<double> heading, horizonPitch, horizonRoll;  // override the photo's GPano pose
};

// ---- The photograph's pose: GPano XMP, or the options in its place -------------------------

void addPoseOptions(CLI::App& app, Options& o) {
  app.add_option("--heading", o.heading,
                 "Compass heading of the panorama's centre, degrees east of north: stored in the "
                 "map (occ:heading) for tours whose nodes say `north: map` (default: GPano's "
                 "PoseHeadingDegrees, if any)")
      ->check(CLI::Range(-360.0, 360.0));
  app.add_option("--horizon-pitch", o.horizonPitch,
                 "The camera's pitch, degrees (up positive): the horizon is levelled by undoing "
                 "it, as Pannellum's horizonPitch (default: GPano's PosePitchDegrees, or 0)")
      ->check(CLI::Range(-90.0, 90.0));
  app.add_option("--horizon-roll", o.horizonRoll,
                 "The camera's roll, degrees (positive: the horizon turns counterclockwise in the "
                 "image), undone like Pannellum's horizonRoll (default: GPano's PoseRollDegrees, "
                 "or 0)")
      ->check(CLI::Range(-180.0, 180.0));
}

// The pose this conversion applies: the input's GPano fields (a photograph; none for an OCC map
// or a cube) with the options in their place.
occ::PhotoPose photoPose(const Options& o) {
  occ::PhotoPose pose = o.cube.empty() ? occ::readPhotoPose(o.in) : occ::PhotoPose{};
  if (o.hfov > 0 || o.vfov > 0) pose.crop.reset();  // the options say where the image lies
  return occ::withOverrides(std::move(pose), {o.heading, o.horizonPitch, o.horizonRoll});
}

// What was applied, in one line (empty when nothing was).
std::string describePose(const occ::PhotoPose& p) {
  std::string s;
  auto add = [&s](const char* format, double a, double b = 0, double c = 0, double d = 0) {
    char b0[160];
    std::snprintf(b0, sizeof b0, format, a, b, c, d);
    s += (s.empty() ? "" : ", ") + std::string(b0);
  };
  if (p.headingDeg) add("heading %g deg", *p.headingDeg);
  if (p.pitchDeg.value_or(0) != 0 || p.rollDeg.value_or(0) != 0)
    add("horizon levelled (pitch %g, roll %g deg)", p.pitchDeg.value_or(0), p.rollDeg.value_or(0));
  if (p.crop)
    add("a %g x %g deg partial panorama placed at yaw %g, pitch %g deg", p.crop->hfovDeg,
        p.crop->vfovDeg, p.crop->centreYawDeg, p.crop->centrePitchDeg);
  return s;
}

int run(const Options& o);

occ::cli::Register reg{
    {"convert", "Convert an equirectangular panorama or an OCC map into an OCC map of any layout",
     [](CLI::App& app) {
       auto o = std::make_shared<Options>();
       app.add_option(
           "IN", o->in,
           "Input: an equirectangular image (EXR, HDR, TIFF, PNG, JPEG, ...; 8-bit "
           "is linearised from sRGB) or an OCC map of any layout (with --cube: OUT only)");
       app.add_option("OUT", o->out, "Output OCC map (OpenEXR, .exr)");
       app.add_option("--layout", o->layout,
                      "Output layout: cross, clover, octahedral, cross-ea, latlong, cube")
           ->capture_default_str();
       auto* d = app.add_option("--delta", o->delta,
                                "Angular texel size at the equator, radians (default: the "
                                "source's own over sqrt 2, twice its texels)")
                     ->check(CLI::Range(1e-5, 0.5));
       app.add_option("--filter", o->filter,
                      "Resampling filter: catmull-rom (clamped cubic taps, sharp where texels are "
                      "small, no ringing) or box (bilinear taps over each texel's footprint)")
           ->check(CLI::IsMember({"box", "catmull-rom"}))
           ->capture_default_str();
       app.add_option("--width", o->width,
                      "Texels around the equator: delta = 2 pi / N, for every layout")
           ->check(CLI::Range(4, 1000000))
           ->excludes(d);
       app.add_option("--tile", o->tile, "Tile side in texels: 16, 32, ..., 4096")
           ->check(CLI::IsMember({16, 32, 64, 128, 256, 512, 1024, 2048, 4096}))
           ->capture_default_str();
       // Every level of a map file has the band the ray caster reads its tiles with (bilinear
       // and bicubic taps up to 2 texels beyond a part, coarser levels through the same band;
       // docs/map-format.md): a map with another band would have to be rebuilt whole when
       // opened, which is what tiles avoid. So only that value is accepted, and any other is
       // refused with the reason rather than silently changed.
       app.add_option("--guard", o->guard,
                      "Guard band in texels: 4, the band of every level of a map file (for a "
                      "W x W/2 latlong image for other tools, crop 4 texels off every side of "
                      "part 0)")
           ->check([](const std::string& v) -> std::string {
             if (v == std::to_string(occ::kRenderGuard)) return {};
             return "a map file's levels all have a guard band of " +
                    std::to_string(occ::kRenderGuard) +
                    " texels, which the ray caster reads tiles with (taps up to 2 texels beyond "
                    "a part, coarser levels alike); another band cannot be streamed. For a "
                    "W x W/2 latlong image, crop 4 texels off every side of part 0";
           })
           ->capture_default_str();
       app.add_option("--pixel-type", o->pixelType,
                      "half, float, or auto: half when the data fits half's range and precision")
           ->check(CLI::IsMember({"auto", "half", "float"}))
           ->capture_default_str();
       app.add_option("--negatives", o->negatives,
                      "Negative texels: keep (default; keeps the mean) or clamp to 0")
           ->check(CLI::IsMember({"keep", "clamp"}))
           ->capture_default_str();
       app.add_option("--hfov", o->hfov,
                      "The input is a partial equirectangular panorama this many degrees wide, "
                      "centred on forward")
           ->check(CLI::Range(0.01, 360.0));
       app.add_option("--vfov", o->vfov, "... and this many degrees high")
           ->check(CLI::Range(0.01, 180.0));
       app.add_option("--cube", o->cube,
                      "The input is a cube: six square face images FRONT RIGHT BACK LEFT UP DOWN, "
                      "each as seen facing that way (Pannellum's cubeMap order; up has the back "
                      "at its top, down the front); then OUT is the only positional argument")
           ->expected(6)
           ->allow_extra_args(false)
           ->excludes("--hfov", "--vfov");
       // `occ convert --cube F R B L U D OUT`: the one positional CLI11 put in IN is OUT.
       app.parse_complete_callback([o] {
         if (o->cube.empty()) {
           if (o->in.empty()) throw CLI::RequiredError("IN");
           if (o->out.empty()) throw CLI::RequiredError("OUT");
           return;
         }
         if (o->in.empty()) throw CLI::RequiredError("OUT");
         if (!o->out.empty())
           throw CLI::ValidationError("--cube", "takes the six faces; give OUT alone");
         o->out = o->in;
         o->in = o->cube[0];
       });
       auto* memory = app.add_option("--memory", o->memoryMiB,
                                     "Memory budget, MiB: the output is written in bands within "
                                     "it (its coarser levels wait in scratch files beside it); the "
                                     "input is read whole as float and may take twice the budget")
                          ->check(CLI::Range(1.0, 1048576.0))
                          ->capture_default_str();
       app.add_option("--max-memory", o->maxMemoryGiB,
                      "The same budget in GiB (the older spelling)")
           ->check(CLI::Range(0.001, 1024.0))
           ->excludes(memory);
       app.add_flag(
           "--timing", o->timing,
           "Print the resampling time and speed in Mtexels/s, and the reading and writing times");
       app.add_flag("--check", o->check,
                    "Print the solid-angle-weighted mean radiance of input and output");
       addPoseOptions(app, *o);
       return [o] { return run(*o); };
     }}};

int run(const Options& o) {
  using occ::cli::Failure;
  for (const auto& f : o.cube) {
    occ::cli::requireReadableFile(f);
    if (occ::samePath(f, o.out))
      throw Failure(o.out + ": output path is an input face; refusing to overwrite it");
  }
  occ::cli::requireReadableFile(o.in);
  if (occ::samePath(o.in, o.out))
    throw Failure(o.out + ": output path is the input file; refusing to overwrite it");
  if (occ::lowerExtension(o.out) != ".exr")
    throw Failure(o.out + ": an OCC map is an OpenEXR file; give the output a .exr name");
  const auto kind = occ::parseLayoutKind(o.layout);
  if (!kind)
    throw Failure("unknown layout '" + o.layout +
                  "' (cross, clover, octahedral, cross-ea, latlong, cube)");
  const auto budget = o.maxMemoryGiB > 0
                          ? std::int64_t(o.maxMemoryGiB * double(std::int64_t(1) << 30))
                          : std::int64_t(o.memoryMiB * double(1 << 20));

  occ::PanoramaOptions popt;
  if (o.hfov > 0) popt.hfovDeg = o.hfov;
  if (o.vfov > 0) popt.vfovDeg = o.vfov;
  popt.maxBytes = 2 * budget;  // the input, whole as float
  const occ::PhotoPose pose = photoPose(o);
  if (pose.crop) {
    popt.hfovDeg = pose.crop->hfovDeg, popt.vfovDeg = pose.crop->vfovDeg;
    popt.centreYawDeg = pose.crop->centreYawDeg, popt.centrePitchDeg = pose.crop->centrePitchDeg;
  }
  // One bar for the whole command (reading, converting, writing: about 35 / 25 / 40 % of the
  // time for a large panorama); lines printed on the way leave it intact.
  occ::cli::ProgressBar bar("convert");
  auto say = [&bar](const char* format, auto... args) {
    std::string line(std::size_t(std::max(0, std::snprintf(nullptr, 0, format, args...))), '\0');
    std::snprintf(line.data(), line.size() + 1, format, args...);
    bar.print(line);
  };
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  occ::EnvMap src;
  {
    const occ::cli::QuietStderr quiet;  // libpng & co. would add their own lines to our one
    src = o.cube.empty() ? occ::loadPanoramaOrMap(o.in, popt, bar.stage(0.0, 0.35))
                         : occ::loadCubeFaces(
                               {o.cube[0], o.cube[1], o.cube[2], o.cube[3], o.cube[4], o.cube[5]},
                               2 * budget, bar.stage(0.0, 0.35));
  }
  const double readSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  for (const std::string& w : pose.warnings) say("%s: %s\n", o.in.c_str(), w.c_str());
  if (const std::string applied = describePose(pose); !applied.empty())
    say("%s: %s\n", o.in.c_str(), applied.c_str());

  const auto counts = occ::sanitizeTexels(
      src, o.negatives == "clamp" ? occ::NegativePolicy::Clamp : occ::NegativePolicy::Keep);
  if (counts.any())
    say("%s: %lld NaN texels set to 0, %lld Inf texels set to the largest finite value, "
        "%lld negative texels %s\n",
        o.in.c_str(), (long long)counts.nan, (long long)counts.inf, (long long)counts.negative,
        o.negatives == "clamp" ? "clamped to 0" : "kept");

  const double delta = o.width > 0   ? occ::kTwoPi / o.width
                       : o.delta > 0 ? o.delta
                                     : occ::defaultDelta(src);
  const auto layoutAt = [&](double d) {
    try {
      // The guard band every level of a map file has (also latlong's: the file is not 2:1).
      return occ::Layout::fromDelta(*kind, d, occ::kRenderGuard);
    } catch (const std::exception& e) {
      throw Failure(std::string("delta ") + std::to_string(d) + ": " + e.what());
    }
  };
  // The output is written in bands (writeMapInBands): what it holds must fit the budget.
  const occ::Layout dst = layoutAt(delta);
  const int bandRows = occ::bandRowsFor(dst, budget);
  if (const std::int64_t outBytes = occ::mapBandBytes(dst, bandRows, o.tile); outBytes > budget)
    throw Failure(o.out + ": writing a " + std::to_string(dst.width()) + " x " +
                  std::to_string(dst.height()) + " map needs " +
                  occ::formatFixed(double(outBytes) / double(1 << 20), 2) +
                  " MiB (its bands, a row of tiles and the levels' exact texels), more than the "
                  "budget of " +
                  std::to_string(budget >> 20) + " MiB (--memory)");

  // The pixel type is chosen before any texel is written, from the input: every filter's
  // texels are weighted means of source texels with weights in [0, 1] summing to 1 (box), or
  // are clamped to the range of the 2 x 2 source texels around each tap (catmull-rom), so no
  // output value leaves the range of the input's (docs/map-format.md).
  occ::MapMetadata meta = src.meta;
  const double pitch = pose.pitchDeg.value_or(0.0), roll = pose.rollDeg.value_or(0.0);
  meta.headingDeg = pose.headingDeg;
  meta.horizonPitchDeg = pitch, meta.horizonRollDeg = roll;
  std::string why;
  if (o.pixelType == "auto") {
    const auto choice = occ::chooseMapPixelType(src);
    meta.pixelType = choice.type;
    why = choice.reason + " (of the input)";
  } else {
    meta.pixelType = o.pixelType == "half" ? occ::PixelType::Half : occ::PixelType::Float;
    why = o.pixelType + ": as --pixel-type asks";
    if (meta.pixelType == occ::PixelType::Half) {
      const auto choice = occ::chooseMapPixelType(src);
      if (choice.type == occ::PixelType::Float)
        why += " (" + choice.reason.substr(7) + " in the input; values beyond 65504 are clamped)";
    }
  }
  say("pixel type %s\n", why.c_str());

  const std::string inName =
      o.cube.empty() ? std::filesystem::path(o.in).filename().string() : src.meta.source;
  meta.source = src.meta.source.empty() || src.meta.source == inName
                    ? inName
                    : inName + " (from " + src.meta.source + ")";
  meta.createdBy = "occ convert";
  occ::MapStats in;
  if (o.check) in = occ::mapStats(src);
  const auto t1 = Clock::now();
  occ::ConvertTiming timing;
  auto bands = std::make_unique<occ::ConvertBands>(
      src, dst, *occ::parseResampleFilter(o.filter),
      occ::horizonRotation(occ::degToRad(pitch), occ::degToRad(roll)));
  occ::writeMapInBands(
      dst, meta, o.out,
      [&](int y0, int rows, float* rgb) {
        (*bands)(y0, rows, rgb);
        if (y0 + rows < dst.height()) return;
        // The input and its copies go before the coarser levels are made.
        timing = bands->timing();
        bands.reset();
        src = {};
      },
      bandRows, bar.stage(0.35, 1.0), o.tile);
  bar.finish();
  const double writeSeconds = std::chrono::duration<double>(Clock::now() - t1).count();
  const double seconds = timing.total();

  const std::size_t levels = occ::levelLayouts(dst).size();
  std::printf(
      "wrote %s: %s, %d x %d texels, delta %.6g rad, guard %d, %zu level%s in %d x %d tiles\n",
      o.out.c_str(), std::string(dst.name()).c_str(), dst.width(), dst.height(), dst.delta(),
      dst.guard(), levels, levels == 1 ? "" : "s", o.tile, o.tile);
  if (o.timing)
    std::printf(
        "resampled %.1f Mtexels in %.3f s: %.1f Mtexels/s (prepare %.3f s, "
        "resample %.3f s: %.1f Mtexels/s)\n",
        double(dst.texelCount()) * 1e-6, seconds, double(dst.texelCount()) * 1e-6 / seconds,
        timing.prepare, timing.resample,
        double(dst.texelCount()) * 1e-6 / std::max(timing.resample, 1e-9));
  if (o.timing)
    std::printf(
        "read the input in %.3f s; resampled and wrote the map (bands, levels and tiles) "
        "in %.3f s\n",
        readSeconds, writeSeconds);
  if (o.check) {
    // The map as written (rounded to half where it is half): its finest level that fits.
    const auto source = occ::openTileSource(o.out);
    int level = 0;
    while (level + 1 < int(source->levels().size()) &&
           source->levels()[std::size_t(level)].layout.texelCount() * 12 > budget)
      ++level;
    const occ::MapStats converted = occ::mapStats(occ::readLevel(*source, level));
    std::printf("mean radiance (solid-angle weighted, luminance): in %.6g, out %.6g (%+.3f %%)%s\n",
                in.meanLuminance, converted.meanLuminance,
                100.0 * (converted.meanLuminance / in.meanLuminance - 1.0),
                level ? (" (of level " + std::to_string(level) + ")").c_str() : "");
  }
  return 0;
}

}  // namespace

// OpenImageIO 2.4 leaks its error string when ImageInput::geterror() reports a truncated file;
// in a sanitizer build LeakSanitizer would turn `occ convert`'s exit status 1 into 23.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:OpenImageIO_v2_4::ImageInput::geterror\n";
}
