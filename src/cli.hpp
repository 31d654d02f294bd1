// The occ command's shared plumbing: subcommands register themselves, errors map to exit codes.
//   exit 0: success; 1: a runtime failure (unreadable input, failed expectation); 2: usage error.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace occ::cli {

// A runtime failure: printed as one line "occ SUB: message", exit status 1.
struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A subcommand: `setup` adds options to its CLI::App and returns the action to run once parsed.
struct Command {
  const char* name;
  const char* summary;
  std::function<std::function<int()>(CLI::App&)> setup;
};

std::vector<Command>& registry();

struct Register {
  explicit Register(Command c) { registry().push_back(std::move(c)); }
};

// Throws Failure naming the file when it does not exist or cannot be read.
void requireReadableFile(const std::string& path);

// Parses "WxH" (or "WXH") into w and h, each in [1, maxSide]; false when malformed.
bool parseSize(const std::string& s, int& w, int& h, int maxSide);

// True when stderr is a terminal (progress bars are drawn only then).
bool stderrIsTerminal();

}  // namespace occ::cli
