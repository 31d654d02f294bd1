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

// The folder holding path, absolute and normalised ("a/../b/t.yaml" -> "/cwd/b"): where files a
// tour or script names relative to itself are looked up.
std::string absoluteParentDir(const std::string& path);

// Throws FileError "PATH: no such file" (or: is a directory, cannot be opened for reading, empty
// file) unless path is a non-empty regular file this process can read: the first check of every
// image reader, so each failure gets its own words.
void requireReadableFile(const std::string& path);

}  // namespace occ
