// OutputFolder (lib/eq/io/output_path.hpp): names that would leave the folder are refused,
// folders are made, existing files are kept unless overwriting is allowed, writes are whole.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "eq/error.hpp"
#include "eq/io/output_path.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using eq::io::OutputFolder;
using eq::test::error_of;

bool is_link(const std::string& path) {
  struct stat info;
  return ::lstat(path.c_str(), &info) == 0 && S_ISLNK(info.st_mode);
}

TEST(BatchOutputPath, WritesUnderTheFolderMakingSubfolders) {
  const std::string dir = eq::iotest::temp_dir();
  const OutputFolder out(dir + "/", false);
  out.write("a/b/./c.png", "bytes");
  EXPECT_EQ(eq::iotest::read_file(dir + "/a/b/c.png"), "bytes");
  EXPECT_TRUE(out.exists("a/b/c.png"));
  EXPECT_FALSE(out.exists("a/b/d.png"));
  EXPECT_EQ(out.prepare("a//b/e.png"), dir + "/a/b/e.png");
  // No temporary file is left behind.
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    files += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);
}

TEST(BatchOutputPath, RefusesNamesThatLeaveTheFolder) {
  const std::string dir = eq::iotest::temp_dir();
  const OutputFolder out(dir, true);
  EXPECT_EQ(error_of([&] { out.prepare("../x.png"); }),
            "refusing the output name '../x.png': a '..' in it would leave '" + dir + "'");
  EXPECT_EQ(error_of([&] { out.prepare("a/../../x.png"); }),
            "refusing the output name 'a/../../x.png': a '..' in it would leave '" + dir + "'");
  EXPECT_EQ(error_of([&] { out.prepare("a/../x.png"); }),
            "refusing the output name 'a/../x.png': a '..' in it would leave '" + dir + "'");
  EXPECT_EQ(error_of([&] { out.prepare("/etc/passwd"); }),
            "refusing the output name '/etc/passwd': it is an absolute path, which would leave '" +
                dir + "'");
  EXPECT_EQ(error_of([&] { out.prepare(""); }), "refusing an empty output name");
  EXPECT_EQ(error_of([&] { out.prepare("./"); }),
            "refusing the output name './': it names the output folder itself");
  EXPECT_EQ(error_of([&] { out.prepare(std::string("a\0b", 3)); }),
            "refusing the output name 'a\\0b': it holds a NUL byte");
  EXPECT_FALSE(fs::exists(dir + "/a"));
}

TEST(BatchOutputPath, RefusesSymbolicLinksInsideTheFolder) {
  const std::string dir = eq::iotest::temp_dir();
  const std::string elsewhere = eq::iotest::temp_dir();
  ASSERT_EQ(::symlink(elsewhere.c_str(), (dir + "/sub").c_str()), 0);
  ASSERT_EQ(::symlink((elsewhere + "/target").c_str(), (dir + "/file.png").c_str()), 0);
  const OutputFolder out(dir, true);
  EXPECT_EQ(error_of([&] { out.write("sub/x.png", "x"); }),
            "refusing the output name 'sub/x.png': '" + dir + "/sub' is a symbolic link");
  EXPECT_EQ(error_of([&] { out.write("file.png", "x"); }),
            "refusing the output name 'file.png': '" + dir + "/file.png' is a symbolic link");
  EXPECT_FALSE(fs::exists(elsewhere + "/x.png"));
  EXPECT_FALSE(fs::exists(elsewhere + "/target"));
  EXPECT_TRUE(is_link(dir + "/file.png"));
  // The output folder itself may be a link.
  const std::string link = eq::iotest::temp_dir() + "/out";
  ASSERT_EQ(::symlink(elsewhere.c_str(), link.c_str()), 0);
  OutputFolder(link, false).write("y.png", "y");
  EXPECT_EQ(eq::iotest::read_file(elsewhere + "/y.png"), "y");
}

TEST(BatchOutputPath, KeepsExistingFilesUnlessAllowed) {
  const std::string dir = eq::iotest::temp_dir();
  eq::iotest::write_file(dir + "/old.png", "old");
  const OutputFolder keep(dir, false);
  EXPECT_EQ(error_of([&] { keep.write("old.png", "new"); }),
            "'" + dir + "/old.png' exists already; not overwriting it (--overwrite replaces it)");
  EXPECT_EQ(eq::iotest::read_file(dir + "/old.png"), "old");
  keep.write("old.png", "resumed", true);  // a resumed run replaces an unfinished record's file
  EXPECT_EQ(eq::iotest::read_file(dir + "/old.png"), "resumed");
  OutputFolder(dir, true).write("old.png", "new");
  EXPECT_EQ(eq::iotest::read_file(dir + "/old.png"), "new");
  fs::create_directory(dir + "/folder.png");
  EXPECT_EQ(error_of([&] { OutputFolder(dir, true).write("folder.png", "x"); }),
            "refusing the output name 'folder.png': '" + dir + "/folder.png' is a folder");
}

TEST(BatchOutputPath, TheFolderMustExist) {
  const std::string dir = eq::iotest::temp_dir();
  EXPECT_EQ(error_of([&] { OutputFolder(dir + "/none", false); }),
            "the output folder '" + dir + "/none' does not exist");
  eq::iotest::write_file(dir + "/file", "");
  EXPECT_EQ(error_of([&] { OutputFolder(dir + "/file", false); }),
            "the output folder '" + dir + "/file' does not exist");
}

}  // namespace
