// occ: one command, many subcommands (see `occ --help`). Thin: parse options, call the engine, print.
#include "src/cli.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include <oneapi/tbb/global_control.h>

namespace occ::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

void requireReadableFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Failure(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw Failure(path + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Failure(path + ": cannot be read (permission denied?)");
}

bool parseSize(const std::string& s, int& w, int& h, int maxSide) {
  const auto x = s.find_first_of("xX");
  if (x == std::string::npos) return false;
  try {
    std::size_t n1 = 0, n2 = 0;
    const long a = std::stol(s.substr(0, x), &n1), b = std::stol(s.substr(x + 1), &n2);
    if (n1 != x || n2 != s.size() - x - 1 || a < 1 || b < 1 || a > maxSide || b > maxSide)
      return false;
    w = int(a), h = int(b);
    return true;
  } catch (...) {
    return false;
  }
}

bool stderrIsTerminal() { return isatty(fileno(stderr)) != 0; }

}  // namespace occ::cli

namespace {

int run(int argc, char** argv) {
  using namespace occ::cli;
  CLI::App app{"occ: walk through places captured as HDR Orthogonal Cross Cylinder (OCC) maps"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "occ 0.1");
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return std::string(a.name) < b.name; });
  std::vector<std::function<int()>> actions(commands.size());
  for (size_t i = 0; i < commands.size(); ++i) {
    CLI::App* sub = app.add_subcommand(commands[i].name, commands[i].summary);
    actions[i] = commands[i].setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, exit status 2, whatever CLI11's own code would be.
    std::string where = "occ";
    for (auto* sub : app.get_subcommands()) where += std::string(" ") + sub->get_name();
    std::cerr << where << ": " << e.what() << " (see '" << where << " --help')\n";
    return 2;
  }
  for (size_t i = 0; i < commands.size(); ++i) {
    CLI::App* sub = app.get_subcommand(commands[i].name);
    if (!sub->parsed()) continue;
    try {
      return actions[i]();
    } catch (const Failure& e) {
      std::cerr << "occ " << commands[i].name << ": " << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "occ " << commands[i].name << ": " << e.what() << "\n";
      return 1;
    }
  }
  return 2;
}

}  // namespace

// oneTBB's worker threads are joined before the process exits (tbb::finalize), not left to end
// during exit: a sanitizer's leak check at exit stops every thread, and one that is in the
// middle of ending crashes it (https://github.com/google/sanitizers/issues/1353).
int main(int argc, char** argv) {
  oneapi::tbb::task_scheduler_handle workers{oneapi::tbb::attach{}};
  const int status = run(argc, argv);
  oneapi::tbb::finalize(workers, std::nothrow);
  return status;
}
