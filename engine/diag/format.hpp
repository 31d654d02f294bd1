// The one number formatter of the messages and reports of the engine: a number reads the same in
// a tour diagnostic, a scene problem, a clamp note and a conversion error.
#pragma once

#include <string>

namespace occ {

// v with at most `significant` significant digits, in C's %g style: "0.5", "1e+07", "65504",
// "nan", "inf".
std::string formatNumber(double v, int significant = 6);

// v with exactly `decimals` digits after the point ("75.0"), C's %f style.
std::string formatFixed(double v, int decimals);

}  // namespace occ
