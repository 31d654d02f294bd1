// Path helpers: the same file through different spellings, lower-case extensions, parent folders.
#include "engine/io/path.hpp"
#include "engine/io/file_error.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace occ {
namespace {

namespace fs = std::filesystem;

TEST(Path, SamePath) {
  const fs::path dir = fs::path(OCC_TEST_TMP) / "io" / "same";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string a = (dir / "a.exr").string();
  std::ofstream(a) << "x";
  EXPECT_TRUE(samePath(a, dir.string() + "/./a.exr"));
  EXPECT_TRUE(samePath(a, dir.string() + "/../" + dir.filename().string() + "/a.exr"));
  EXPECT_FALSE(samePath(a, dir.string() + "/b.exr"));
  fs::create_symlink(a, dir / "link.exr");
  EXPECT_TRUE(samePath(a, (dir / "link.exr").string()));
  // Neither exists: compared as written, normalised.
  EXPECT_TRUE(samePath(dir.string() + "/new/x.png", dir.string() + "/new/./x.png"));
}

TEST(Path, LowerExtension) {
  EXPECT_EQ(lowerExtension("maps/Hall.EXR"), ".exr");
  EXPECT_EQ(lowerExtension("tour.yaml"), ".yaml");
  EXPECT_EQ(lowerExtension("a.b/c"), "");
  EXPECT_EQ(lowerExtension("noext"), "");
  EXPECT_EQ(lowerExtension("dir/.profile"), "");
  EXPECT_EQ(lowerExtension("x.tar.GZ"), ".gz");
}

TEST(Path, CreateParentDirectories) {
  const fs::path root = fs::path(OCC_TEST_TMP) / "io" / "parents";
  fs::remove_all(root);
  createParentDirectories((root / "a" / "b" / "file.png").string());
  EXPECT_TRUE(fs::is_directory(root / "a" / "b"));
  EXPECT_FALSE(fs::exists(root / "a" / "b" / "file.png"));
  createParentDirectories("file-in-the-working-directory.png");  // no parent: nothing to do
  std::ofstream((root / "plain").string()) << "x";
  try {
    createParentDirectories((root / "plain" / "sub" / "f.png").string());
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  (root / "plain" / "sub").string() + ": cannot create folder", 0),
              0u)
        << e.what();
  }
}

}  // namespace
}  // namespace occ
