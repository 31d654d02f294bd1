// occ import pannellum CONFIG.json OUTDIR, occ import marzipano DATA.js OUTDIR: another viewer's
// tour as OUTDIR/tour.yaml with panorama: nodes, for occ build (engine/author/import.hpp).
#include "engine/author/import.hpp"
#include "src/cli.hpp"
#include "src/cli_progress.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

struct Options {
  std::string config, out, aspect = "16:9", tiles;
  bool force = false;
};

int run(occ::ImportFormat format, const Options& o);

bool parseAspect(const std::string& s, double& aspect) {
  const auto colon = s.find(':');
  try {
    std::size_t n1 = 0, n2 = 0;
    const double a = std::stod(s.substr(0, colon), &n1);
    const double b = colon == std::string::npos ? 1.0 : std::stod(s.substr(colon + 1), &n2);
    if (n1 != (colon == std::string::npos ? s.size() : colon) ||
        (colon != std::string::npos && n2 != s.size() - colon - 1) || !(a > 0) || !(b > 0))
      return false;
    aspect = a / b;
    return aspect >= 0.1 && aspect <= 10;
  } catch (...) {
    return false;
  }
}

void addCommon(CLI::App& sub, Options& o, const char* what) {
  sub.add_option("CONFIG", o.config, what)->required();
  sub.add_option("OUTDIR", o.out,
                 "Folder for tour.yaml (created; photos are referenced where they are)")
      ->required();
  sub.add_option("--aspect", o.aspect,
                 "Width:height of the view the source viewer showed, for converting vertical and "
                 "horizontal fov")
      ->capture_default_str()
      ->check([](const std::string& s) {
        double a;
        return parseAspect(s, a) ? std::string()
                                 : "aspect '" + s + "' is not W:H (a ratio in [0.1, 10])";
      });
  sub.add_flag("--force", o.force, "Replace an existing OUTDIR/tour.yaml");
}

occ::cli::Register reg{
    {"import", "Import a Pannellum or Marzipano tour as a tour file for occ build",
     [](CLI::App& app) {
       auto o = std::make_shared<Options>();
       app.require_subcommand(1);
       auto* pan = app.add_subcommand(
           "pannellum", "A Pannellum config.json (a tour with scenes, or one panorama)");
       addCommon(*pan, *o, "Pannellum's JSON config");
       auto* mar = app.add_subcommand("marzipano", "A Marzipano Tool export's data.js");
       addCommon(*mar, *o, "Marzipano's data.js (var data = {...};)");
       mar->add_option(
              "--tiles", o->tiles,
              "Where the cube tiles are, relative to data.js: {id} scene, {z} level, {f} face "
              "(f r b l u d), {x} column, {y} row")
           ->default_str(occ::ImportOptions{}.marzipanoTiles);
       app.footer(
           "Writes OUTDIR/tour.yaml; tiled panoramas (Pannellum multires, Marzipano tiles) become "
           "six\n"
           "face images in OUTDIR/faces/<node>/. What occ has no place for is a warning with its "
           "JSON\n"
           "path. docs/tour-format.md has the mapping.\nExit status: 0 success, 1 a photo or tile "
           "missing "
           "or unreadable, 2 a broken or unknown config\nor a usage error; either failure writes "
           "nothing.");
       return [o, pan] {
         return run(pan->parsed() ? occ::ImportFormat::Pannellum : occ::ImportFormat::Marzipano,
                    *o);
       };
     }}};

int run(occ::ImportFormat format, const Options& o) {
  occ::ImportOptions io;
  parseAspect(o.aspect, io.aspect);
  io.force = o.force;
  if (!o.tiles.empty()) io.marzipanoTiles = o.tiles;
  occ::ImportResult r;
  try {
    occ::cli::ProgressBar bar("import");
    r = occ::importTour(format, o.config, o.out, io, bar.fn());
  } catch (const occ::ConfigError& e) {
    std::cerr << e.diagnostic.str() << "\n";
    return 2;
  }
  for (const auto& w : r.warnings) std::cerr << w.str() << "\n";
  std::printf(
      "wrote %s: %d node%s, %d hotspot%s%s, %zu warning%s\n", r.tourFile.c_str(), r.nodes,
      r.nodes == 1 ? "" : "s", r.hotspots, r.hotspots == 1 ? "" : "s",
      r.facesAssembled
          ? (", " + std::to_string(r.facesAssembled) + " faces assembled from tiles").c_str()
          : "",
      r.warnings.size(), r.warnings.size() == 1 ? "" : "s");
  return 0;
}

}  // namespace
