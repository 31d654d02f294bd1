// How long work reports how far it got, everywhere in the engine (which prints nothing itself).
#pragma once

#include <functional>

namespace occ {

// Called with the fraction done, in [0, 1], from the calling thread; may be empty.
using ProgressFn = std::function<void(double)>;

}  // namespace occ
