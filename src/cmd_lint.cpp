// occ lint TOUR: validates a tour and reports what would break a walkthrough, FILE:LINE:COLUMN.
#include "engine/tour/lint.hpp"
#include "src/cli.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

occ::cli::Register reg{
    {"lint", "Check a tour: validation, reachability, links without a way back, limits, maps",
     [](CLI::App& app) {
       auto tour = std::make_shared<std::string>();
       auto json = std::make_shared<bool>(false);
       auto noMaps = std::make_shared<bool>(false);
       app.add_option("TOUR", *tour, "The tour file (YAML, docs/tour-format.md)")->required();
       app.add_flag("--json", *json,
                    "Machine-readable output: {file, errors, warnings, diagnostics: [{file, line, "
                    "column, severity, code, message}]}");
       app.add_flag("--no-map-headers", *noMaps,
                    "Do not open the map files (skips the unreadable-map and resolution checks)");
       app.footer(
           "Exit status: 0 when there are no errors (warnings allowed), 1 with errors, 2 for "
           "usage errors.\nErrors: every load error (unknown keys, types, ranges, duplicate ids, "
           "unknown targets, missing maps),\nnodes unreachable from start, hotspots outside "
           "their node's limits, unreadable maps.\nWarnings: links without a way back, map "
           "resolution more than 4x off the tour's median, map paths\noutside the tour's folder.");
       return [=] {
         occ::LintOptions o;
         o.readMapHeaders = !*noMaps;
         const occ::LintResult r = occ::lintTour(*tour, o);
         if (*json) {
           std::fputs(occ::lintJson(*tour, r).c_str(), stdout);
         } else {
           for (const auto& d : r.diagnostics) std::printf("%s\n", d.str().c_str());
           std::printf("%s: %d error%s, %d warning%s\n", tour->c_str(), r.errors,
                       r.errors == 1 ? "" : "s", r.warnings, r.warnings == 1 ? "" : "s");
         }
         return r.errors > 0 ? 1 : 0;
       };
     }}};

}  // namespace
