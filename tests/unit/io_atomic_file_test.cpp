// AtomicFile: a file appears whole on commit() and not at all otherwise.
#include "eq/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "eq/error.hpp"

#include "io_support.hpp"

namespace eq::io {
namespace {

std::size_t entries(const std::string& dir) {
  return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir),
                                                std::filesystem::directory_iterator()));
}

mode_t mode_of(const std::string& path) {
  struct stat s;
  EXPECT_EQ(::stat(path.c_str(), &s), 0);
  return s.st_mode & 07777;
}

TEST(IoAtomicFile, CommitMakesTheFileAppearWhole) {
  const std::string dir = iotest::temp_dir();
  const std::string path = dir + "/out.jsonl";
  {
    AtomicFile file(path);
    EXPECT_EQ(std::filesystem::path(file.temporary_path()).parent_path(), dir);
    EXPECT_EQ(std::filesystem::path(file.temporary_path())
                  .filename()
                  .string()
                  .rfind(".out.jsonl.tmp.", 0),
              0u);
    file.write("first line\n");
    file.write(std::string(100000, 'x'));
    EXPECT_FALSE(std::filesystem::exists(path));
    file.commit();
    EXPECT_THROW(file.commit(), Error);
    EXPECT_THROW(file.write("late"), Error);
  }
  EXPECT_EQ(iotest::read_file(path), "first line\n" + std::string(100000, 'x'));
  EXPECT_EQ(entries(dir), 1u);  // no temporary file left
  // A new file gets 0666 minus the umask.
  const mode_t mask = ::umask(022);
  ::umask(mask);
  EXPECT_EQ(mode_of(path), 0666 & ~mask);
}

TEST(IoAtomicFile, WithoutCommitNothingAppearsAndNothingIsLeft) {
  const std::string dir = iotest::temp_dir();
  {
    AtomicFile file(dir + "/new.png");
    file.write("half a file");
    EXPECT_EQ(entries(dir), 1u);  // the temporary file
  }
  EXPECT_EQ(entries(dir), 0u);
  iotest::write_file(dir + "/old.png", "old");
  {
    AtomicFile file(dir + "/old.png");
    file.write("new");
  }
  EXPECT_EQ(iotest::read_file(dir + "/old.png"), "old");
  EXPECT_EQ(entries(dir), 1u);
}

TEST(IoAtomicFile, ReplacesAnExistingFileKeepingItsMode) {
  const std::string dir = iotest::temp_dir();
  const std::string path = dir + "/old.png";
  iotest::write_file(path, "old");
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  AtomicFile file(path);
  file.write("new");
  file.commit();
  EXPECT_EQ(iotest::read_file(path), "new");
  EXPECT_EQ(mode_of(path), 0640u);
}

TEST(IoAtomicFile, RefusesToOverwriteWhenAskedTo) {
  const std::string dir = iotest::temp_dir();
  const std::string path = dir + "/taken";
  iotest::write_file(path, "old");
  try {
    AtomicFile file(path, false);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "'" + path + "' exists already; not overwriting it");
  }
  // A file that appears between construction and commit is not replaced either.
  const std::string late = dir + "/late";
  {
    AtomicFile file(late, false);
    file.write("mine");
    iotest::write_file(late, "theirs");
    EXPECT_THROW(file.commit(), Error);
  }
  EXPECT_EQ(iotest::read_file(late), "theirs");
  EXPECT_EQ(entries(dir), 2u);
  AtomicFile fresh(dir + "/fresh", false);
  fresh.write("ok");
  fresh.commit();
  EXPECT_EQ(iotest::read_file(dir + "/fresh"), "ok");
}

TEST(IoAtomicFile, AMissingFolderIsAnErrorNamingTheFile) {
  const std::string path = iotest::temp_dir() + "/no/such/folder/out.png";
  try {
    AtomicFile file(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'" + path + "'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos);
  }
}

}  // namespace
}  // namespace eq::io
