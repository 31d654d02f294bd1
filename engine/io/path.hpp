// Small path helpers shared by the engine and the command.
#pragma once

#include <string>

namespace occ {

// True when the two paths name the same file (also through symlinks or ./ differences).
bool samePath(const std::string& a, const std::string& b);

// The file name's extension with its dot, lower-case (".exr" for "Maps/Hall.EXR"); "" when it
// has none (std::filesystem's rule: ".profile" has none).
std::string lowerExtension(const std::string& path);

// Creates the folders leading to path (its parent directory and above) when missing. Throws
// FileError naming the folder when one cannot be created.
void createParentDirectories(const std::string& path);

}  // namespace occ
