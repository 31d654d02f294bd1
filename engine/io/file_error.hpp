// The error of every file operation of the engine: its message starts with the path of the file
// concerned ("maps/hall.exr: truncated OpenEXR file"), so that a command prints it as one line.
#pragma once

#include <stdexcept>

namespace occ {

struct FileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace occ
