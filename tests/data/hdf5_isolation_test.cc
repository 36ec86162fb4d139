// HDF5 reads run first in a forked child (src/data/hdf5_isolation.h): what kills or hangs the child becomes a
// DatasetError in this process, which goes on.
#include "../../src/data/hdf5_isolation.h"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../testing/errors.h"
#include "h5_writer.h"
#include "vild/data/dataset.h"

namespace vild::data::h5 {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing_util::ErrorOf;
using testing_util::TempDir;

// Restores isolation and the timeout variable whatever a test set.
class Hdf5IsolationTest : public ::testing::Test {
 protected:
  Hdf5IsolationTest() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {}
  ~Hdf5IsolationTest() override {
    SetHdf5Isolation(true);
    unsetenv("VILD_HDF5_TIMEOUT");
  }
  TempDir dir_;
};

TEST_F(Hdf5IsolationTest, ReadRunsInAnotherProcess) {
  const std::string marker = dir_.File("pid");
  ProbeInChild("f.h5", [&] { std::ofstream(marker) << ::getpid(); });
  long child = 0;
  std::ifstream(marker) >> child;
  EXPECT_GT(child, 0);
  EXPECT_NE(child, static_cast<long>(::getpid()));
}

TEST_F(Hdf5IsolationTest, SegfaultInChildBecomesDatasetErrorNamingFileAndSignal) {
  const std::string error = ErrorOf([] { ProbeInChild("damaged.h5", [] { ::raise(SIGSEGV); }); });
  EXPECT_THAT(error, AllOf(HasSubstr("damaged.h5: libhdf5 crashed reading this file"), HasSubstr("SIGSEGV")));
}

TEST_F(Hdf5IsolationTest, AbortInChildIsCaughtAsSigabrt) {
  EXPECT_THROW(ProbeInChild("a.h5", [] { std::abort(); }), DatasetError);
  EXPECT_THAT(ErrorOf([] { ProbeInChild("a.h5", [] { std::abort(); }); }), HasSubstr("SIGABRT"));
}

TEST_F(Hdf5IsolationTest, HangIsKilledAfterTimeoutOf1Second) {
  setenv("VILD_HDF5_TIMEOUT", "1", 1);
  const std::string error = ErrorOf([] {
    ProbeInChild("loop.h5", [] {
      for (;;) ::pause();
    });
  });
  EXPECT_THAT(error, HasSubstr("loop.h5: libhdf5 did not finish reading this file in 1 s"));
}

TEST_F(Hdf5IsolationTest, ChildDatasetErrorIsRethrownWithItsMessage) {
  try {
    ProbeInChild("x.h5", [] { throw DatasetError("x.h5: observations: shape (3, 4), expected (3, 17)"); });
    FAIL() << "no error";
  } catch (const DatasetError& e) {
    EXPECT_STREQ(e.what(), "x.h5: observations: shape (3, 4), expected (3, 17)");
  }
}

TEST_F(Hdf5IsolationTest, ChildInvalidArgumentKeepsItsType) {
  EXPECT_THROW(ProbeInChild("x.h5", [] { throw std::invalid_argument("unknown env 'Foo-v0'"); }),
               std::invalid_argument);
}

TEST_F(Hdf5IsolationTest, ChildOutOfMemoryIsDatasetError) {
  const std::string error = ErrorOf([] { ProbeInChild("big.h5", [] { throw std::bad_alloc(); }); });
  EXPECT_THAT(error, HasSubstr("big.h5: reading this file needs more memory than the machine has"));
}

TEST_F(Hdf5IsolationTest, OffMeansNoChildAndNoRead) {
  SetHdf5Isolation(false);
  const std::string marker = dir_.File("pid");
  ProbeInChild("f.h5", [&] { std::ofstream(marker) << ::getpid(); });
  EXPECT_FALSE(std::filesystem::exists(marker));
}

TEST_F(Hdf5IsolationTest, ReadIsolatedReturnsTheInProcessValue) {
  int calls_here = 0;
  const int v = ReadIsolated("f.h5", [&] { return ++calls_here * 7; });
  EXPECT_EQ(v, 7);  // the child's increment stays in the child
  EXPECT_EQ(calls_here, 1);
}

// Two inputs from the fuzzer (scripts/fuzz.sh) that crash / hang libhdf5 1.10.8 in its metadata parsing when read
// in process: both now end in a DatasetError naming the file.
std::string Damaged(const std::string& name) { return std::string(VILD_TEST_SOURCE_DIR) + "/tests/data/damaged/" + name; }

TEST_F(Hdf5IsolationTest, LoadDatasetOfFileThatSegfaultsLibhdf5NamesFile) {
  const std::string path = Damaged("metadata_segv.h5");
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path); }), HasSubstr(path + ": libhdf5 crashed reading this file (SIG"));
}

TEST_F(Hdf5IsolationTest, LoadDatasetOfFileThatLoopsLibhdf5StopsAfter2Seconds) {
  setenv("VILD_HDF5_TIMEOUT", "2", 1);
  const std::string path = Damaged("metadata_loop.h5");
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path); }), HasSubstr(path + ": libhdf5 did not finish reading this file in 2 s"));
}

}  // namespace
}  // namespace vild::data::h5
