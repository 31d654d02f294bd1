// `occ convert` and `occ info` end to end: bad inputs (one line naming the file, exit 1, no
// output file), image formats, partial panoramas, quiet when stderr is not a terminal.
#include "engine/maps/convert.hpp"
#include "tests/maps/maps_test_util.hpp"
#include "tests/occ_command.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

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

std::string q(const std::string& s) { return "'" + s + "'"; }

using test::writeImage;

std::vector<float> gradient(int w, int h, int nch, float scale) {
  std::vector<float> px(std::size_t(w) * h * nch);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < nch; ++c) px[(std::size_t(y) * w + x) * nch + c] = scale * float(x + y + c) / float(w + h);
  return px;
}

// A failure: exit 1, one line on stderr that names `file`, and no output file.
void expectFailure(const CmdResult& r, const std::string& file, const std::string& out, const std::string& what) {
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
  EXPECT_DOUBLE_EQ(h.layout.delta(), kTwoPi / 128);  // the source's own resolution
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
  EXPECT_NE(r.out.find("1 NaN texels set to 0, 1 Inf texels set to the largest finite value, 2 negative texels kept"),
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
  const CmdResult r = occ("bench-convert " + q(in) + " --size 256 --runs 2 --layouts cross,cube --csv " + q(csv));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resampled to 256 x 128 float"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\ncross "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\ncube "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("target 50 Mtexels/s (cross): median whole conversion "), std::string::npos) << r.out;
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
}

}  // namespace
}  // namespace occ
