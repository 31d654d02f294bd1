// `occ convert` and `occ info` end to end: bad inputs (one line naming the file, exit 1, no
// output file), image formats, partial panoramas, quiet when stderr is not a terminal, tiled
// maps and their bad files, a 4096-wide panorama.
#include "engine/diag/format.hpp"
#include "engine/maps/convert.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/maps/tiled_map_writer.hpp"
#include "tests/maps/maps_test_util.hpp"
#include "tests/occ_command.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace occ {
namespace {

namespace fs = std::filesystem;

using CmdResult = test::OccResult;

// Runs the occ binary with stdout and stderr captured to files (so stderr is not a terminal).
CmdResult occ(const std::string& args) {
  return test::runOcc(args, fs::path(test::tmpPath("stdout.txt")).parent_path().string());
}

std::string q(const std::string& s) {
  return "'" + s + "'";
}

using test::writeImage;

std::vector<float> gradient(int w, int h, int nch, float scale) {
  std::vector<float> px(std::size_t(w) * h * nch);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < nch; ++c)
        px[(std::size_t(y) * w + x) * nch + c] = scale * float(x + y + c) / float(w + h);
  return px;
}

// A failure: exit 1, one line on stderr that names `file`, and no output file.
void expectFailure(const CmdResult& r, const std::string& file, const std::string& out,
                   const std::string& what) {
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  if (!out.empty()) {
    EXPECT_FALSE(fs::exists(out)) << out;
  }
  // Nothing half-written beside the target either.
  if (!out.empty()) {
    for (const auto& e : fs::directory_iterator(fs::path(out).parent_path()))
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

TEST(CliConvert, ConvertsAnExrAndInfoDescribesIt) {
  const std::string in = test::tmpPath("pano.exr"), out = test::tmpPath("pano-cross.exr");
  writeImage(in, 128, 64, 3, OIIO::TypeDesc::FLOAT, gradient(128, 64, 3, 2.0f));
  const CmdResult r = occ("convert " + q(in) + " " + q(out) + " --check --timing");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no progress bar: stderr is not a terminal
  EXPECT_NE(r.out.find("pixel type half: "), std::string::npos) << r.out;
  const MapHeader h = readMapHeader(out);
  EXPECT_EQ(h.layout.kind(), LayoutKind::Cross);
  EXPECT_DOUBLE_EQ(h.layout.delta(), kTwoPi / 128 / std::sqrt(2.0));  // the source's over sqrt 2
  EXPECT_EQ(h.layout.guard(), 4);
  EXPECT_EQ(h.meta.createdBy, "occ convert");
  EXPECT_EQ(h.meta.source, "pano.exr");

  const CmdResult info = occ("info --json " + q(out));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("\"layout\": \"cross\""), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"nan_texels\": 0"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"pixel_type\": \"half\""), std::string::npos) << info.out;
}

// One input with every special value: NaN, Inf, small negatives, and a sun beyond half.
TEST(CliConvert, NanInfNegativesAndASunAreCountedAndMakeAFloatMap) {
  const std::string in = test::tmpPath("bad-values.exr"), out = test::tmpPath("out.exr");
  std::vector<float> px = gradient(64, 32, 3, 1.0f);
  px[0] = std::numeric_limits<float>::quiet_NaN();
  px[3] = std::numeric_limits<float>::infinity();
  px[6] = -0.003f;
  px[9] = -0.002f;
  for (int c = 0; c < 3; ++c) px[(10 * 64 + 20) * 3 + c] = 2.0e6f;
  writeImage(in, 64, 32, 3, OIIO::TypeDesc::FLOAT, px);
  const CmdResult r = occ("convert " + q(in) + " " + q(out) + " --layout octahedral");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("1 NaN texels set to 0, 1 Inf texels set to the largest finite value, 2 "
                       "negative texels kept"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("pixel type float: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("65504"), std::string::npos) << r.out;
  const EnvMap m = readMap(out);
  EXPECT_EQ(m.layout.kind(), LayoutKind::Octahedral);
  EXPECT_EQ(m.meta.pixelType, PixelType::Float);
  const MapStats s = mapStats(m);
  EXPECT_EQ(s.counts.nan + s.counts.inf, 0);
}

// Every bad input is tested on the engine (input_test.cpp); here the command's side of it: a
// truncated PNG (libpng prints its own complaint, which must not reach the user), and an output
// path equal to the input, also spelled differently.
TEST(CliConvert, BadInputsFailWithOneLineNamingTheFileAndNoOutput) {
  const std::string out = test::tmpPath("never.exr");
  const std::string whole = test::tmpPath("whole.png");
  writeImage(whole, 256, 128, 3, OIIO::TypeDesc::UINT8, gradient(256, 128, 3, 0.9f));
  std::ifstream in(whole, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::string cut = test::tmpPath("cut.png");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expectFailure(occ("convert " + q(cut) + " " + q(out)), cut, out, "truncated");

  // A failed conversion over an existing map leaves that map as it was, byte for byte.
  const std::string kept = test::tmpPath("kept.exr");
  ASSERT_EQ(occ("convert " + q(whole) + " " + q(kept)).status, 0);
  const std::string keptBytes = test::readBytes(kept);
  expectFailure(occ("convert " + q(cut) + " " + q(kept)), cut, "", "truncated");
  EXPECT_EQ(test::readBytes(kept), keptBytes);
  for (const auto& e : fs::directory_iterator(fs::path(kept).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();

  const std::string good = test::tmpPath("good.exr");
  writeImage(good, 64, 32, 3, OIIO::TypeDesc::FLOAT, gradient(64, 32, 3, 1.0f));
  const auto before = fs::file_size(good);
  const std::string alias = fs::path(good).parent_path().string() + "/./good.exr";
  const CmdResult same = occ("convert " + q(good) + " " + q(alias));
  expectFailure(same, alias, "", "input");
  EXPECT_EQ(fs::file_size(good), before);
  EXPECT_EQ(readMapHeader(good).width, 64);
}

// The conversion benchmark on a small input: a row per layout, every run in the CSV, and the
// line comparing the first layout with the target.
TEST(CliBenchConvert, TimesEveryLayoutAndWritesEveryRun) {
  const std::string in = test::tmpPath("bench-pano.exr"), csv = test::tmpPath("bench.csv");
  writeImage(in, 128, 64, 3, OIIO::TypeDesc::FLOAT, gradient(128, 64, 3, 2.0f));
  const CmdResult r =
      occ("bench-convert " + q(in) + " --size 256 --runs 2 --layouts cross,cube --csv " + q(csv));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resampled to 256 x 128 float"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\ncross "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\ncube "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("target 50 Mtexels/s (cross): median whole conversion "), std::string::npos)
      << r.out;
  std::ifstream f(csv);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(f, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0], "layout,width,height,texels,run,allocate_s,prepare_s,resample_s,total_s");
  EXPECT_EQ(lines[1].rfind("cross,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[4].rfind("cube,", 0), 0u) << lines[4];

  const CmdResult bad = occ("bench-convert " + q(in) + " --layouts cross,hexagon");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("unknown layout 'hexagon'"), std::string::npos) << bad.err;
  EXPECT_EQ(occ("bench-convert " + q(test::tmpPath("no-such.exr"))).status, 1);
}

TEST(CliConvert, UsageErrorsExitTwo) {
  EXPECT_EQ(occ("convert a.exr b.exr --delta 0.01 --width 100").status, 2);
  EXPECT_EQ(occ("convert a.exr b.exr --tile 48").status, 2);
  EXPECT_EQ(occ("convert a.exr b.exr --tile 8192").status, 2);
  EXPECT_EQ(occ("convert a.exr b.exr --memory 100 --max-memory 1").status, 2);
  EXPECT_EQ(occ("info a.exr --memory 0").status, 2);
  // Every level of a map file has guard 4: another band is refused with the reason.
  const CmdResult guard = occ("convert a.exr b.exr --guard 0");
  EXPECT_EQ(guard.status, 2);
  EXPECT_NE(guard.err.find("--guard: a map file's levels all have a guard band of 4 texels"),
            std::string::npos)
      << guard.err;
}

// The budget (--memory MiB, or --max-memory GiB): the output is written in bands, two bands (one
// filled while the other is written) and its level 1 must fit; the input is held whole as float
// and may take twice the budget.
TEST(CliConvert, MemoryBudget) {
  const std::string in = test::tmpPath("pano.exr"), out = test::tmpPath("out.exr");
  writeImage(in, 1024, 512, 3, OIIO::TypeDesc::FLOAT,
             gradient(1024, 512, 3, 1.0f));  // 6 MiB as float
  expectFailure(occ("convert " + q(in) + " " + q(out) + " --memory 2"), in, out,
                "more than the budget of 4 MiB");
  expectFailure(occ("convert " + q(in) + " " + q(out) + " --max-memory 0.001"), in, out, "budget");
  // The input fits twice 4 MiB; the 1032 x 668 output (at the source's own delta, --width
  // 1024) does not: what the band writer holds (mapBandBytes: two bands of 64 rows, a row of
  // tiles, the exact texels of the levels' streams) is more.
  const Layout own = Layout::fromWidth(LayoutKind::Cross, 1024, kRenderGuard);
  const std::int64_t need = mapBandBytes(own, bandRowsFor(own, 4 << 20), kDefaultTileSize);
  ASSERT_GT(need, 4 << 20);
  expectFailure(occ("convert " + q(in) + " " + q(out) + " --width 1024 --memory 4"), out, out,
                "needs " + formatFixed(double(need) / double(1 << 20), 2) +
                    " MiB (its bands, a row of tiles and the levels' exact texels), more than "
                    "the budget of 4 MiB");
  const std::string enough = std::to_string((need >> 20) + 2);
  const CmdResult ok = occ("convert " + q(in) + " " + q(out) + " --width 1024 --memory " + enough);
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(readMapHeader(out).layout.width(), 1032);
  EXPECT_EQ(occ("info " + q(out) + " --memory 4").status, 0);
  // The default delta (twice the source's texels) is kept at any budget the writer fits in:
  // no other delta is chosen for it, and a budget below what it needs names that.
  EnvMap pano;
  pano.layout = Layout::fromWidth(LayoutKind::LatLong, 1024, 0);
  const Layout twice = Layout::fromDelta(LayoutKind::Cross, defaultDelta(pano), kRenderGuard);
  const CmdResult roomy = occ("convert " + q(in) + " " + q(out) + " --memory 64");
  ASSERT_EQ(roomy.status, 0) << roomy.err;
  EXPECT_EQ(roomy.err, "");
  EXPECT_GT(twice.width(), 1400);
  EXPECT_EQ(readMapHeader(out).layout.width(), twice.width());
  const CmdResult tight = occ("convert " + q(in) + " " + q(out) + " --memory 6");
  EXPECT_EQ(tight.status, 1);
  EXPECT_NE(tight.err.find("more than the budget of 6 MiB (--memory)"), std::string::npos)
      << tight.err;
}

// A tiled map end to end: --tile, what info prints of it, and the bad tiled files (truncated,
// header-only) that info and convert refuse with one line naming the file, writing nothing.
TEST(CliConvert, TiledMapsAndTheirBadFiles) {
  const std::string in = test::tmpPath("pano.exr"), out = test::tmpPath("oct.exr");
  writeImage(in, 256, 128, 3, OIIO::TypeDesc::FLOAT, gradient(256, 128, 3, 2.0f));
  const CmdResult r =
      occ("convert " + q(in) + " " + q(out) + " --layout octahedral --tile 32 --guard 4");
  ASSERT_EQ(r.status, 0) << r.err;
  const MapHeader h = readMapHeader(out);
  const std::vector<Layout> levels = levelLayouts(h.layout);
  ASSERT_EQ(levels.size(), 4u);  // delta 2 pi / 256 = 0.0245, 0.049, 0.098, 0.196
  EXPECT_TRUE(h.tiled);
  EXPECT_EQ(h.tileSize, 32);
  EXPECT_EQ(h.levels, 4);
  EXPECT_NE(r.out.find("guard 4, 4 levels in 32 x 32 tiles"), std::string::npos) << r.out;
  const CmdResult info = occ("info " + q(out));
  ASSERT_EQ(info.status, 0) << info.err;
  std::string sizes;
  for (const Layout& l : levels)
    sizes += (sizes.empty() ? " " : ", ") + std::to_string(l.width()) + " x " +
             std::to_string(l.height());
  EXPECT_NE(info.out.find("  tiled        32 x 32 tiles, 4 levels:" + sizes + "\n"),
            std::string::npos)
      << info.out;
  EXPECT_NE(
      info.out.find("  statistics   from level 0 (" + std::to_string(levels[0].width()) + " x "),
      std::string::npos)
      << info.out;
  const CmdResult json = occ("info --json " + q(out));
  ASSERT_EQ(json.status, 0) << json.err;
  EXPECT_NE(json.out.find("\"tiled\": true, \"tile_size\": 32, \"levels\": [{\"width\": " +
                          std::to_string(levels[0].width())),
            std::string::npos)
      << json.out;
  EXPECT_NE(json.out.find("\"stats_level\": 0"), std::string::npos) << json.out;

  const std::string bytes = test::readBytes(out);
  const std::size_t tables = std::size_t(test::tablesStart(out));
  const std::string cut = test::tmpPath("cut.exr"), headers = test::tmpPath("header-only.exr");
  test::writeBytes(cut, bytes.substr(0, bytes.size() * 3 / 4));
  test::writeBytes(headers, bytes.substr(0, tables) + std::string(4096, '\0'));
  const std::string again = test::tmpPath("again.exr");
  for (const std::string& bad : {cut, headers}) {
    SCOPED_TRACE(bad);
    expectFailure(occ("info " + q(bad)), bad, "", "truncated");
    expectFailure(occ("info --json " + q(bad)), bad, "", "truncated");
    expectFailure(occ("convert " + q(bad) + " " + q(again)), bad, again, "truncated");
  }
}

// A 4096-wide panorama (the 16384-wide one is tools/bench_real_size.sh's): its cross map opens
// through tiles and `occ info` takes its statistics from level 2 (the first of at most 4 M
// texels, at the default delta: the source's over sqrt 2), whose mean
// is level 0's to 0.1 %.
TEST(CliConvert, A4096WidePanoramaConvertsAndInfoAnswersFromACoarseLevel) {
  const std::string in = test::tmpPath("pano4k.exr"), out = test::tmpPath("cross4k.exr");
  const int W = 4096, H = 2048;
  std::vector<float> px(std::size_t(W) * H * 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c)
        px[(std::size_t(y) * W + x) * 3 + c] =
            1.0f + 0.5f * std::sin(0.01f * float(x + 2 * c)) * std::cos(0.013f * float(y));
  writeImage(in, W, H, 3, OIIO::TypeDesc::HALF, px);
  const CmdResult r = occ("convert " + q(in) + " " + q(out));
  ASSERT_EQ(r.status, 0) << r.err;
  const MapHeader h = readMapHeader(out);
  EXPECT_EQ(h.width, 5801);
  EXPECT_EQ(h.height, 3704);
  EXPECT_EQ(h.tileSize, kDefaultTileSize);
  const CmdResult info = occ("info --json " + q(out));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("\"stats_level\": 2, \"stats_texels\": " + std::to_string(1456 * 938)),
            std::string::npos)
      << info.out;
  const std::size_t at = info.out.find("\"mean\": ");
  ASSERT_NE(at, std::string::npos);
  const double mean1 = std::stod(info.out.substr(at + 8));
  const MapStats s0 = mapStats(readMap(out));
  EXPECT_NEAR(mean1, s0.meanLuminance, 1e-3 * s0.meanLuminance);
  const auto src = openTileSource(out, 1);  // no budget needed to open
  EXPECT_EQ(src->levels().size(), levelLayouts(h.layout).size());
}

}  // namespace
}  // namespace occ
