// Problems found in a file a user wrote (tours, scenes, playback scripts), as values (OpenImageIO
// style): every problem of a file is collected and reported at once, each as
// `FILE:LINE:COLUMN: error: message`, so that a user fixes them all in one pass instead of one
// run per typo.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace occ {

enum class Severity { Error, Warning };

// A place in a source file, 1-based (0 when unknown: the diagnostic then names only the file).
struct SourceMark {
  int line = 0;
  int column = 0;
};

struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  Severity severity = Severity::Error;
  std::string message;
  // A stable identifier of the check that fired ("unknown-key", "unreachable", ...), for --json.
  std::string code;

  // "FILE:LINE:COLUMN: error: message" ("FILE: error: message" when the place is unknown).
  std::string str() const;
};

std::string_view severityName(Severity s);  // "error" / "warning"

// "FILE:LINE:COLUMN" ("FILE:LINE", "FILE" when the place is not known).
std::string placeText(const std::string& file, SourceMark mark);

// Newline-separated str() of every diagnostic.
std::string joinDiagnostics(const std::vector<Diagnostic>& ds);
bool hasErrors(const std::vector<Diagnostic>& ds);

}  // namespace occ
