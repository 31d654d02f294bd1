// Commands that write files (docs/robustness.md): none overwrites one of its inputs; a failure
// or an interrupt (SIGINT, as Ctrl-C sends) leaves the previous output byte-identical and no
// temporary file behind. Runs the real `occ` (OCC_BINARY) as a child process.
#include "engine/maps/map_file.hpp"
#include "tests/robustness/robustness_util.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <set>
#include <thread>

extern char** environ;

using namespace occ;
using namespace occ::robustness;

namespace {

// Starts `occ ARGS...` with stdout and stderr to `log`; returns its pid, or -1 (a test failure)
// when it cannot start. Callers must never signal or wait for -1: kill(-1, SIGINT) would
// interrupt every process this user may signal.
pid_t spawnOcc(const std::vector<std::string>& args, const fs::path& log) {
  if (!fs::exists(OCC_BINARY)) {
    ADD_FAILURE() << "the occ binary is missing: " << OCC_BINARY;
    return -1;
  }
  std::vector<std::string> argv = {OCC_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // SIGINT as a terminal sends it: with its default action, even when this test runs where
  // it is ignored (a background job of a non-interactive shell inherits SIG_IGN).
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, OCC_BINARY, &fa, &attr, cargv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0 || pid <= 0) {
    ADD_FAILURE() << "cannot start " << OCC_BINARY << " (posix_spawn: " << rc << ")";
    return -1;
  }
  return pid;
}

int waitStatus(pid_t pid) {
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, 0), pid);
  return status;
}

// Runs occ to completion: its exit status (-1 when killed) and its output.
std::pair<int, std::string> runOcc(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = spawnOcc(args, log);
  if (pid <= 0) return {-1, ""};
  const int status = waitStatus(pid);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readBytes(log)};
}

std::set<std::string> filesIn(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

// A latlong panorama (plain 2:1 EXR, as a camera would give) with a gradient.
void writePanorama(const fs::path& path, int width) {
  EnvMap m = EnvMap::allocate(Layout::fromWidth(LayoutKind::LatLong, width, 0));
  for (int j = 0; j < m.height(); ++j)
    for (int i = 0; i < m.width(); ++i) {
      float* t = m.texel(i, j);
      t[0] = float(i) / float(m.width());
      t[1] = float(j) / float(m.height());
      t[2] = 0.25f;
    }
  writeMap(m, path.string());
}

// A previous output: a small valid map, different from anything the commands write.
std::string writePreviousMap(const fs::path& path) {
  EnvMap m = EnvMap::allocate(Layout::fromWidth(LayoutKind::Cross, 16, 1));
  for (float& v : m.rgb) v = 3.0f;
  m.meta.source = "the previous output";
  writeMap(m, path.string());
  return readBytes(path);
}

struct SweepResult {
  int interrupted = 0;  // runs that SIGINT stopped
  bool completed = false;
};

// Starts the command again and again, sending SIGINT after a growing delay, until one run ends
// by itself. After every interrupted run the previous output must be byte-identical and the
// folders must hold exactly the files they held before (no temporary file).
SweepResult interruptSweep(const std::vector<std::string>& args, const fs::path& output,
                           const std::string& previous, const std::vector<fs::path>& dirs,
                           const fs::path& log) {
  std::vector<std::set<std::string>> before;
  for (const auto& d : dirs) before.push_back(filesIn(d));
  SweepResult r;
  // From 30 ms, growing by 40 % each run: the signal lands while reading, resampling or
  // rendering, and writing.
  for (double delay = 0.03; delay < 120.0 && !r.completed; delay *= 1.4) {
    const pid_t pid = spawnOcc(args, log);
    if (pid <= 0) return r;  // the failure is recorded; never kill(-1, ...)
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    kill(pid, SIGINT);
    const int status = waitStatus(pid);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      // It finished before the signal: the output is the new, complete map.
      r.completed = true;
      EXPECT_NE(readBytes(output), previous);
      EXPECT_NO_THROW(readMap(output.string()));
      continue;
    }
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT)
        << "after " << delay << " s: status " << status << ", output:\n" << readBytes(log);
    if (readBytes(output) != previous) {
      // The signal came after the rename, the commit point (while the process was exiting):
      // the output must then be the new, complete map, and nothing else may be left behind.
      EXPECT_NO_THROW(readMap(output.string())) << "SIGINT after " << delay << " s";
      for (std::size_t i = 0; i < dirs.size(); ++i) EXPECT_EQ(filesIn(dirs[i]), before[i]);
      r.completed = true;
      continue;
    }
    ++r.interrupted;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const std::set<std::string> now = filesIn(dirs[i]);
      EXPECT_EQ(now, before[i]) << "SIGINT after " << delay << " s left files behind in " << dirs[i];
      for (const auto& f : now)
        if (!before[i].count(f)) fs::remove(dirs[i] / f);  // so that later runs are judged alone
    }
  }
  return r;
}

}  // namespace

TEST(Commands, ConvertRefusesToOverwriteItsInputUnderAnySpelling) {
  const fs::path dir = scratchDir("cmd_same_path");
  const fs::path in = dir / "pano.exr";
  writePanorama(in, 64);
  const std::string original = readBytes(in);
  fs::create_symlink(in, dir / "link.exr");
  for (const std::string& out : {in.string(), (dir / "." / "pano.exr").string(), (dir / "link.exr").string()}) {
    const auto [code, output] = runOcc({"convert", in.string(), out, "--layout", "cross"}, dir / "log.txt");
    EXPECT_EQ(code, 1) << output;
    EXPECT_EQ(output, "occ convert: " + out + ": output path is the input file; refusing to overwrite it\n");
    EXPECT_EQ(readBytes(in), original) << "the input changed (output spelled " << out << ")";
  }
  EXPECT_EQ(filesIn(dir), (std::set<std::string>{"pano.exr", "link.exr", "log.txt"}));
}

TEST(Commands, AFailedConvertLeavesThePreviousOutputIntact) {
  const fs::path dir = scratchDir("cmd_failed");
  const fs::path out = dir / "out.exr";
  const std::string previous = writePreviousMap(out);
  // A truncated input: the read fails after the output path was accepted.
  writePanorama(dir / "pano.exr", 256);
  const std::string pano = readBytes(dir / "pano.exr");
  writeBytes(dir / "cut.exr", pano.substr(0, pano.size() / 2));
  fs::remove(dir / "pano.exr");
  const auto [code, output] = runOcc({"convert", (dir / "cut.exr").string(), out.string()}, dir / "log.txt");
  EXPECT_EQ(code, 1);
  EXPECT_EQ(output.rfind("occ convert: " + (dir / "cut.exr").string() + ": ", 0), 0u) << output;
  EXPECT_EQ(readBytes(out), previous);
  EXPECT_EQ(filesIn(dir), (std::set<std::string>{"cut.exr", "out.exr", "log.txt"}));
}

TEST(Commands, SigintDuringConvertLeavesThePreviousOutputAndNoTemporaryFile) {
  const fs::path dir = scratchDir("cmd_sigint_convert");
  const fs::path in = dir / "pano.exr", out = dir / "out.exr", logDir = scratchDir("cmd_sigint_convert_log");
  writePanorama(in, 1024);
  const std::string input = readBytes(in);
  const std::string previous = writePreviousMap(out);
  const SweepResult r = interruptSweep(
      {"convert", in.string(), out.string(), "--layout", "cross", "--width", "1024", "--pixel-type", "float"},
      out, previous, {dir}, logDir / "log.txt");
  EXPECT_GE(r.interrupted, 3) << "the command finished too fast to be interrupted";
  EXPECT_TRUE(r.completed) << "the command never finished";
  EXPECT_EQ(readBytes(in), input);
}

TEST(Commands, SigintDuringSynthLeavesThePreviousOutputAndNoTemporaryFile) {
  const fs::path dir = scratchDir("cmd_sigint_synth"), maps = dir / "maps";
  const fs::path logDir = scratchDir("cmd_sigint_synth_log");
  fs::create_directories(maps);
  writeBytes(dir / "scene.yaml", R"(title: one room
materials:
  wall: {texture: brick, color: [0.7, 0.4, 0.3], color2: [0.9, 0.9, 0.9], size: [0.24, 0.075], line: 0.01}
rooms:
  - {id: room, min: [0, 0, -4], max: [4, 2.7, 0], walls: wall}
viewpoints:
  - {name: centre, position: [2, 1.6, -2]}
)");
  const std::string scene = readBytes(dir / "scene.yaml");
  const fs::path out = maps / "centre.exr";
  const std::string previous = writePreviousMap(out);
  const SweepResult r = interruptSweep({"synth", (dir / "scene.yaml").string(), maps.string(), "--width", "512",
                                        "--ss", "4"},
                                       out, previous, {dir, maps}, logDir / "log.txt");
  EXPECT_GE(r.interrupted, 3) << "the command finished too fast to be interrupted";
  EXPECT_TRUE(r.completed) << "the command never finished: " << readBytes(logDir / "log.txt");
  EXPECT_EQ(readBytes(dir / "scene.yaml"), scene);
}
