// The paper's Table 1 (Section 4.1): solid angle per texel over a layout's used texels.
#pragma once

#include "engine/geometry/layout.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace occ {

struct SolidAngleStats {
  std::string map;             // cube, cylinder90, latlong, cross, clover, octahedral, cross-ea
  std::int64_t samples = 0;    // used texels (the statistics count only these)
  double total = 0, min = 0, max = 0, avg = 0, dev = 0;  // dev: population standard deviation
  double covered = 0;          // percent of the sphere, 100 * total / 4 pi
  std::int64_t texels = 0;     // everything stored, guard band included
  double usedFraction = 0;     // samples / texels
};

// Statistics of one layout with the centre rule (as the paper measures, Table 1), or with the
// exact per-texel integrals where the layout has them (`exact`; octahedral falls back to centre).
SolidAngleStats solidAngleStats(const Layout& layout, bool exact = false);

// The paper's "Cylinder(90)" row: one XZ cylinder map alone, W x H, all texels, no guard.
SolidAngleStats cylinder90Stats(double delta);

// All rows in the paper's order, then ours: cube, cylinder90, latlong, cross, octahedral,
// clover, cross-ea.
std::vector<SolidAngleStats> table1(double delta);

// Solid angle per texel of a whole layout image, row-major, NaN outside the used region
// (the data of the paper's Fig. 11).
std::vector<float> solidAngleImage(const Layout& layout);

}  // namespace occ
