// importTour (engine/author/import.hpp): the config read, every file it names checked, tiled
// faces assembled beside their place, and everything renamed into OUTDIR at the end, so that a
// failure at any step leaves OUTDIR as it was.
#include "engine/author/import.hpp"

#include "engine/io/image.hpp"
#include "engine/maps/cube_input.hpp"
#include "engine/maps/map_file.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace occ {

namespace {

// Files and folders written so far; removed unless commit() was called.
class Staging {
 public:
  ~Staging() {
    if (committed_) return;
    std::error_code ec;
    for (const auto& [tmp, target] : files_) fs::remove(tmp, ec);
    for (auto it = dirs_.rbegin(); it != dirs_.rend(); ++it) fs::remove(*it, ec);  // only if empty
  }
  // Creates `dir` and its parents, remembering those that did not exist.
  void makeDirs(const fs::path& dir) {
    std::vector<fs::path> missing;
    for (fs::path p = dir; !p.empty() && !fs::exists(p); p = p.parent_path()) missing.push_back(p);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw MapError(dir.string() + ": cannot create the folder: " + ec.message());
    dirs_.insert(dirs_.end(), missing.rbegin(), missing.rend());
  }
  std::string stage(const fs::path& target) {
    const fs::path tmp = target.parent_path() / (std::string(".")
                                                     .append(target.filename().string())
                                                     .append(".import-")
                                                     .append(std::to_string(getpid())));
    files_.emplace_back(tmp, target);
    return tmp.string();
  }
  void commit() {
    for (const auto& [tmp, target] : files_) {
      std::error_code ec;
      fs::rename(tmp, target, ec);
      if (ec)
        throw MapError(target.string() +
                       ": cannot rename the written file into place: " + ec.message());
    }
    committed_ = true;
  }

 private:
  std::vector<std::pair<fs::path, fs::path>> files_;
  std::vector<fs::path> dirs_;
  bool committed_ = false;
};

void requireFile(const std::string& file, const std::string& jsonPath) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw MapError(file + ": no such file (named by " + jsonPath + ")");
}

// One face from its tiles: tile (x, y) at (x, y) * tileSize, the last row and column as wide as
// the face leaves. Written as the tiles were stored: 8 or 16-bit PNG, else float EXR.
void assembleFace(const TiledCube& tc, int face, const std::string& tmpPath,
                  const std::string& finalPath) {
  const int n = tc.faceSize, ts = tc.tileSize;
  std::vector<float> pixels(std::size_t(n) * n * 3, 0.0f);
  int bits = 8;
  bool integer = true;
  for (std::size_t y = 0; y < tc.tiles[face].size(); ++y)
    for (std::size_t x = 0; x < tc.tiles[face][y].size(); ++x) {
      const std::string& path = tc.tiles[face][y][x];
      const RgbImage tile = readRgbImage(path, false);
      const int w = std::min(ts, n - int(x) * ts), h = std::min(ts, n - int(y) * ts);
      if (tile.width != w || tile.height != h)
        throw MapError(path + ": a tile of " + std::to_string(tile.width) + " x " +
                       std::to_string(tile.height) + ", expected " + std::to_string(w) + " x " +
                       std::to_string(h));
      integer = integer && tile.integer;
      bits = std::max(bits, tile.bits);
      for (int j = 0; j < h; ++j)
        std::copy_n(tile.rgb.data() + std::size_t(j) * w * 3, std::size_t(w) * 3,
                    pixels.data() + ((std::size_t(y) * ts + j) * n + std::size_t(x) * ts) * 3);
    }
  const StoredAs as = !integer ? StoredAs::Float : bits > 8 ? StoredAs::UInt16 : StoredAs::UInt8;
  // The format from the final name's extension; the temporary file is renamed at the end.
  writeImageStored(tmpPath, n, n, 3, pixels.data(), as, finalPath);
}

// A tiled scene's faces are PNG when its first tile is an integer format (8 or 16 bit), else EXR.
std::string faceExtension(const TiledCube& tc) {
  for (const auto& row : tc.tiles[0])
    for (const auto& tile : row) {
      std::string e = fs::path(tile).extension().string();
      for (char& c : e) c = char(std::tolower((unsigned char)c));
      return e == ".exr" || e == ".hdr" || e == ".tif" || e == ".tiff" ? ".exr" : ".png";
    }
  return ".png";
}

}  // namespace

void placeFaces(ImportedTour& tour, const std::string& outDir) {
  for (ImportedNode& n : tour.nodes) {
    if (!n.tiles) continue;
    const std::string ext = faceExtension(*n.tiles);
    n.panorama.files.clear();
    for (int f = 0; f < kCubeFaceCount; ++f)
      n.panorama.files.push_back((fs::path(outDir) / "faces" / safeFileStem(n.id) /
                                  (std::string(cubeFaceName(CubeFace(f))) + ext))
                                     .string());
  }
}

ImportResult importTour(ImportFormat format, const std::string& config, const std::string& outDirIn,
                        const ImportOptions& options, const ProgressFn& progress) {
  const auto doc = loadJson(
      config, format == ImportFormat::Marzipano ? JsonWrapper::JsVariable : JsonWrapper::None);
  ImportedTour tour = format == ImportFormat::Pannellum ? readPannellum(*doc, options)
                                                        : readMarzipano(*doc, options);

  const fs::path outDir = fs::absolute(outDirIn).lexically_normal();
  const fs::path tourFile = outDir / "tour.yaml";
  std::error_code ec;
  if (fs::exists(tourFile, ec) && !options.force)
    throw std::runtime_error(tourFile.string() + ": exists; --force replaces it");
  if (fs::exists(outDir, ec) && !fs::is_directory(outDir, ec))
    throw std::runtime_error(outDir.string() + ": exists and is not a folder");

  // Every file the config names, before anything is written.
  int faces = 0;
  for (ImportedNode& n : tour.nodes) {
    for (std::size_t i = 0; i < n.panorama.files.size(); ++i)
      if (!n.panorama.files[i].empty()) requireFile(n.panorama.files[i], n.filePaths[i]);
    if (!n.tiles) continue;
    for (int f = 0; f < kCubeFaceCount; ++f, ++faces)
      for (const auto& row : n.tiles->tiles[f])
        for (const auto& tile : row) requireFile(tile, n.tiles->tilePaths[f].front());
  }
  placeFaces(tour, outDir.string());
  const std::string text = tourYaml(tour, outDir.string());
  // The tour must load as written (a failure here is a bug of the writer, said as such).
  TourLoadOptions lo;
  lo.checkMapFiles = false;
  const TourLoad check = parseTour(text, tourFile.string(), lo);
  if (!check.ok())
    throw std::runtime_error("occ import wrote a tour that does not load: " +
                             joinDiagnostics(check.diagnostics));

  Staging staging;
  staging.makeDirs(outDir);
  int done = 0;
  for (const ImportedNode& n : tour.nodes) {
    if (!n.tiles) continue;
    for (int f = 0; f < kCubeFaceCount; ++f) {
      const fs::path target = n.panorama.files[std::size_t(f)];
      staging.makeDirs(target.parent_path());
      assembleFace(*n.tiles, f, staging.stage(target), target.string());
      if (progress) progress(double(++done) / std::max(1, faces));
    }
  }
  {
    const std::string tmp = staging.stage(tourFile);
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw MapError(tourFile.string() + ": cannot write");
  }
  staging.commit();

  ImportResult r;
  r.tourFile = tourFile.string();
  r.warnings = doc->warnings;
  r.nodes = int(tour.nodes.size());
  for (const auto& n : tour.nodes) r.hotspots += int(n.hotspots.size());
  r.facesAssembled = faces;
  return r;
}

}  // namespace occ
