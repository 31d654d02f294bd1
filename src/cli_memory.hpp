// `--memory MIB` of the commands that draw maps (render, play, view, bench): the budget of the
// process's one tile cache (engine/maps/tile_cache.hpp), and the message that names the budget a
// frame needs when it does not fit.
#pragma once

#include "engine/maps/tile_cache.hpp"
#include "src/cli.hpp"

#include <cstdint>
#include <string>

namespace occ::cli {

// Adds `--memory MIB` (default kDefaultCacheBytes) to app.
inline CLI::Option* addMemoryOption(CLI::App& app, std::int64_t& mib) {
  return app
      .add_option("--memory", mib,
                  "Memory budget, MiB: the texels of every map's tiles in the tile cache "
                  "(a map that is not tiled is also read whole)")
      ->check(CLI::Range(std::int64_t(1), std::int64_t(32768)))
      ->capture_default_str();
}

// The budget needed, in whole MiB, rounded up.
inline std::int64_t neededMib(const TileBudgetError& e) {
  return (e.neededBytes + (std::int64_t(1) << 20) - 1) >> 20;
}

// Runs f; a TileBudgetError becomes a Failure saying which --memory would do.
template <class F>
auto withMemoryHint(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const TileBudgetError& e) {
    throw Failure(std::string(e.what()) + " (run with --memory " + std::to_string(neededMib(e)) +
                  " or more)");
  }
}

}  // namespace occ::cli
