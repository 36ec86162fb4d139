#include "vild/core/files.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "vild/core/stats.h"
#include "vild/core/text.h"

namespace vild {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vild_files_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(WriteTextAtomicallyTest, AFullDiskKeepsTheOldFileRemovesTheTemporaryAndNamesThePath) {
  if (::access("/dev/full", W_OK) != 0) GTEST_SKIP() << "no /dev/full";
  const std::string dir = TempDir("full");
  const std::string path = dir + "/best_model.pt";
  WriteTextAtomically(path, "old");
  fs::create_symlink("/dev/full", path + ".tmp");  // the next write meets ENOSPC
  std::string error;
  try {
    WriteTextAtomically(path, "new");
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("cannot write " + path + ": No space left on device"), std::string::npos) << error;
  EXPECT_EQ(Read(path), "old");
  EXPECT_FALSE(fs::is_symlink(path + ".tmp"));
  fs::remove_all(dir);
}

TEST(ReplaceAtomicallyTest, AWriterThatThrowsLeavesNoTemporaryAndReportsItsFirstLine) {
  const std::string dir = TempDir("replace");
  const std::string path = dir + "/checkpoint.pt";
  WriteTextAtomically(path, "old");
  std::string error;
  try {
    ReplaceAtomically(path, [](const std::string& tmp) {
      std::ofstream(tmp) << "partial";
      throw std::runtime_error("disk on fire\nframe #0: a backtrace");
    });
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_EQ(error, "cannot write " + path + ": disk on fire (the previous file, if any, is unchanged)");
  EXPECT_EQ(Read(path), "old");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  fs::remove_all(dir);
}

TEST(FileSinkTest, AFullDiskIsReportedAtCloseNotByAThrowFromWrite) {
  if (::access("/dev/full", W_OK) != 0) GTEST_SKIP() << "no /dev/full";
  FileSink sink("/dev/full");
  sink.Write("abc", 3);
  sink.Write("def", 3);  // dropped after the first error, no throw
  EXPECT_THROW(sink.Close(), std::runtime_error);
}

TEST(DirLockTest, ASecondLockOnTheSameDirectoryFailsNamingItAndThePid) {
  const std::string dir = TempDir("lock");
  {
    DirLock first(dir);
    std::string error;
    try {
      DirLock second(dir);
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
    EXPECT_NE(error.find("run directory " + dir + " is in use by another vild process (pid " +
                         std::to_string(::getpid()) + ")"),
              std::string::npos)
        << error;
  }
  EXPECT_NO_THROW(DirLock again(dir)) << "released with its owner";
  fs::remove_all(dir);
}

TEST(PrintableNameTest, ControlCharactersAndDelAreEscapedAndUtf8Kept) {
  EXPECT_EQ(PrintableName("a\x1b[2Jb\tc\x7f"), "a\\x1b[2Jb\\x09c\\x7f");
  EXPECT_EQ(PrintableName("σ_0.25"), "σ_0.25");
}

TEST(SpearmanTest, AnyNonFiniteInputGivesNaNNotACorrelation) {
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({NAN, NAN, NAN}, {0.1, 0.2, 0.3})));
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1.0, INFINITY, 3.0}, {0.1, 0.2, 0.3})));
  EXPECT_DOUBLE_EQ(SpearmanCorrelation({1.0, 2.0, 3.0}, {0.1, 0.2, 0.3}), 1.0);
}

}  // namespace
}  // namespace vild
