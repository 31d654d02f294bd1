// `occ lint TOUR`: everything loading checks, plus what makes a tour valid but broken to walk:
// nodes unreachable from the start, links without a way back (warning), hotspots outside their
// node's pitch (or yaw) limits, map files missing or unreadable, maps whose resolution differs
// from the tour's others by more than 4x (warning), and map paths that leave the tour's folder
// (warning). Every finding is a Diagnostic with the file, line and column it concerns.
#pragma once

#include "engine/diag/diagnostic.hpp"
#include "engine/tour/tour.hpp"

#include <string>
#include <vector>

namespace occ {

// How far a map's angular resolution may differ from the tour's median before lint warns.
inline constexpr double kLintResolutionRatio = 4.0;

struct LintOptions {
  bool readMapHeaders = true;  // open every map's header (unreadable files, resolution check)
};

struct LintResult {
  std::vector<Diagnostic> diagnostics;  // sorted by line, then column
  int errors = 0, warnings = 0;
};

LintResult lintTour(const std::string& path, const LintOptions& options = {});

// The checks that need only the tour itself (graph, limits, paths), appended to `out`; lintTour
// runs these after loading. `resolutions` holds each node's map texel size in radians (0 when
// unknown), or is empty to skip the resolution check.
void lintGraph(const Tour& tour, const std::vector<double>& resolutions,
               std::vector<Diagnostic>& out);

// The result as JSON: {"file", "errors", "warnings", "diagnostics": [{"file", "line",
// "column", "severity", "code", "message"}]}.
std::string lintJson(const std::string& file, const LintResult& r);

// A string's characters as a JSON string literal's contents (quotes, backslashes and control
// characters escaped): lint's JSON and occ build's stamp.
std::string jsonEscape(const std::string& s);

}  // namespace occ
