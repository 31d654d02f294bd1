#include "engine/io/path.hpp"

#include "engine/io/file_error.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

namespace occ {

namespace fs = std::filesystem;

bool samePath(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  const auto ca = fs::weakly_canonical(a, ec);
  const auto cb = fs::weakly_canonical(b, ec);
  return !ec && ca == cb;
}

std::string lowerExtension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

void createParentDirectories(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw FileError(parent.string() + ": cannot create folder (" + ec.message() + ")");
}

std::string absoluteParentDir(const std::string& path) {
  std::error_code ec;
  fs::path abs = fs::absolute(fs::path(path), ec);
  if (ec) abs = fs::path(path);
  return abs.lexically_normal().parent_path().string();
}

void requireReadableFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FileError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw FileError(path + ": is a directory, expected an image");
  if (!std::ifstream(path, std::ios::binary))
    throw FileError(path + ": cannot be opened for reading");
  if (fs::file_size(path, ec) == 0) throw FileError(path + ": empty file");
}

}  // namespace occ
