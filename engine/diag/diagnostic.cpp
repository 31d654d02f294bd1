#include "engine/diag/diagnostic.hpp"

#include <algorithm>

namespace occ {

std::string_view severityName(Severity s) {
  return s == Severity::Error ? "error" : "warning";
}

std::string placeText(const std::string& file, SourceMark mark) {
  std::string out = file;
  if (mark.line > 0) {
    // Appended piece by piece: `":" + std::to_string(n)` trips GCC 12's false -Wrestrict.
    out += ':';
    out += std::to_string(mark.line);
    if (mark.column > 0) {
      out += ':';
      out += std::to_string(mark.column);
    }
  }
  return out;
}

std::string Diagnostic::str() const {
  std::string out = placeText(file, {line, column});
  out += ": ";
  out += severityName(severity);
  out += ": ";
  out += message;
  return out;
}

std::string joinDiagnostics(const std::vector<Diagnostic>& ds) {
  std::string out;
  for (const auto& d : ds) {
    if (!out.empty()) out += '\n';
    out += d.str();
  }
  return out;
}

bool hasErrors(const std::vector<Diagnostic>& ds) {
  return std::any_of(ds.begin(), ds.end(),
                     [](const Diagnostic& d) { return d.severity == Severity::Error; });
}

}  // namespace occ
