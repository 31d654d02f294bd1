#include "engine/diag/format.hpp"

#include <algorithm>
#include <cstdio>

namespace occ {

std::string formatNumber(double v, int significant) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(significant, 1, 17), v);
  return buf;
}

std::string formatFixed(double v, int decimals) {
  // Large enough for any double printed with %f and up to 20 decimals (|v| < 1e308).
  char buf[352];
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 20), v);
  return buf;
}

}  // namespace occ
