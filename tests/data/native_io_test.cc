#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../testing/errors.h"
#include "h5_writer.h"
#include "make_dataset.h"
#include "vild/core/rng.h"
#include "vild/data/dataset.h"

namespace vild::data {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing_util::ErrorOf;
using testing_util::H5Writer;
using testing_util::MakeDataset;

class NativeIoTest : public ::testing::Test {
 protected:
  NativeIoTest() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {}
  std::string File(const std::string& name) const { return dir_.File(name); }
  // A saved valid dataset (K = 3, 1200 rows: large enough to be chunked and compressed) and its path.
  std::string SaveBase(const Dataset& d, const std::string& name = "demos.h5") {
    const std::string path = File(name);
    SaveDataset(d, path);
    return path;
  }
  testing_util::TempDir dir_;
};

void ExpectSame(const Dataset& a, const Dataset& b) {
  EXPECT_EQ(a.meta.env_id, b.meta.env_id);
  EXPECT_EQ(a.meta.obs_dim, b.meta.obs_dim);
  EXPECT_EQ(a.meta.act_dim, b.meta.act_dim);
  EXPECT_EQ(a.meta.source, b.meta.source);
  EXPECT_EQ(a.meta.generator_version, b.meta.generator_version);
  EXPECT_EQ(a.meta.seed, b.meta.seed);
  ASSERT_EQ(a.demonstrators.size(), b.demonstrators.size());
  for (size_t k = 0; k < a.demonstrators.size(); ++k) {
    EXPECT_EQ(a.demonstrators[k].name, b.demonstrators[k].name);
    EXPECT_EQ(a.demonstrators[k].noise_type, b.demonstrators[k].noise_type);
    EXPECT_EQ(a.demonstrators[k].noise_level, b.demonstrators[k].noise_level);
    EXPECT_EQ(a.demonstrators[k].true_mean_return, b.demonstrators[k].true_mean_return);
  }
  EXPECT_EQ(a.observations, b.observations);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.next_observations, b.next_observations);
  EXPECT_EQ(a.demonstrator, b.demonstrator);
  EXPECT_EQ(a.episode, b.episode);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.terminated, b.terminated);
  EXPECT_EQ(a.truncated, b.truncated);
  EXPECT_EQ(a.rewards, b.rewards);
}

TEST_F(NativeIoTest, RoundTripIsExactWithMetadataAndOptionals) {
  Dataset d = MakeDataset(3, 3, 400, 4, 2);  // 3600 rows: chunked + deflated
  Rng rng(7);
  for (auto& x : d.observations) x = static_cast<float>(rng.Normal());
  for (auto& r : d.rewards) r = rng.Normal() * 1e3;  // float64 precision must survive
  d.meta.seed = 18446744073709551615ull;
  d.meta.generator_version = "vild 0.1.0";
  d.meta.source = "vild generate --env Test-v0 --noise \"gaussian\"";
  d.demonstrators[0] = {"gaussian_0.01 \xCF\x83", "gaussian", 0.01, 4312.123456789};
  d.demonstrators[1] = {"unknown", "", std::nullopt, std::nullopt};
  d.demonstrators[2].true_mean_return = -1.0 / 3.0;
  const std::string path = SaveBase(d);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  ExpectSame(d, LoadDataset(path));
}

TEST_F(NativeIoTest, RoundTripWithoutOptionals) {
  Dataset d = MakeDataset(2, 1, 3, 1, 1, /*next=*/false, /*rewards=*/false);
  d.meta.seed = std::nullopt;
  const Dataset back = LoadDataset(SaveBase(d));
  ExpectSame(d, back);
  EXPECT_FALSE(back.has_next_observations());
  EXPECT_FALSE(back.has_rewards());
}

TEST_F(NativeIoTest, WritesTheDocumentedLayout) {
  const std::string path = SaveBase(MakeDataset(2, 3, 200));  // 1200 rows
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  auto type_of = [f](const char* name, H5T_class_t& cls, size_t& size, H5T_sign_t& sign) {
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    const hid_t t = H5Dget_type(d);
    cls = H5Tget_class(t);
    size = H5Tget_size(t);
    sign = H5Tget_sign(t);
    H5Tclose(t);
    H5Dclose(d);
  };
  H5T_class_t cls;
  size_t size;
  H5T_sign_t sign;
  for (const char* name : {"observations", "actions", "next_observations"}) {
    type_of(name, cls, size, sign);
    EXPECT_EQ(cls, H5T_FLOAT) << name;
    EXPECT_EQ(size, 4u) << name;
  }
  for (const char* name : {"demonstrator", "episode", "step"}) {
    type_of(name, cls, size, sign);
    EXPECT_EQ(cls, H5T_INTEGER) << name;
    EXPECT_EQ(size, 4u) << name;
    EXPECT_EQ(sign, H5T_SGN_2) << name;
  }
  for (const char* name : {"terminated", "truncated"}) {
    type_of(name, cls, size, sign);
    EXPECT_EQ(cls, H5T_INTEGER) << name;
    EXPECT_EQ(size, 1u) << name;
    EXPECT_EQ(sign, H5T_SGN_NONE) << name;
  }
  type_of("rewards", cls, size, sign);
  EXPECT_EQ(cls, H5T_FLOAT);
  EXPECT_EQ(size, 8u);
  // Observations (1200 rows) are chunked and deflated.
  const hid_t d = H5Dopen2(f, "observations", H5P_DEFAULT);
  const hid_t dcpl = H5Dget_create_plist(d);
  EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED);
  unsigned flags = 0;
  size_t nelmts = 1;
  unsigned level = 0;
  EXPECT_GE(H5Pget_filter_by_id2(dcpl, H5Z_FILTER_DEFLATE, &flags, &nelmts, &level, 0, nullptr, nullptr), 0);
  EXPECT_EQ(level, 4u);
  H5Pclose(dcpl);
  H5Dclose(d);
  for (const char* attr : {"format", "format_version", "env_id", "obs_dim", "act_dim", "num_demonstrators", "source",
                           "generator_version", "seed", "demonstrators"}) {
    EXPECT_GT(H5Aexists_by_name(f, "/", attr, H5P_DEFAULT), 0) << attr;
  }
  H5Fclose(f);
}

TEST_F(NativeIoTest, SaveRejectsAnInvalidDatasetAndWritesNothing) {
  Dataset d = MakeDataset();
  d.actions[5] = NAN;
  const std::string path = File("bad.h5");
  EXPECT_THAT(ErrorOf([&] { SaveDataset(d, path); }), HasSubstr("actions[2][1]: NaN"));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(NativeIoTest, SaveIntoAMissingDirectoryFailsCleanly) {
  const std::string path = File("no/such/dir/demos.h5");
  EXPECT_THAT(ErrorOf([&] { SaveDataset(MakeDataset(), path); }), HasSubstr("cannot create HDF5 file"));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(NativeIoTest, AFailedRenameRemovesTheTemporaryFile) {
  // `path` is a non-empty directory: the file is written, but cannot replace it.
  const std::string path = File("occupied");
  fs::create_directories(fs::path(path) / "child");
  EXPECT_THAT(ErrorOf([&] { SaveDataset(MakeDataset(), path); }), HasSubstr("cannot move"));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_TRUE(fs::is_directory(path));
}

TEST_F(NativeIoTest, AWriteInterruptedMidwayLeavesNoFileAndKeepsTheOldOne) {
  // The file-size limit (RLIMIT_FSIZE) makes the kernel refuse the writes past 64 KiB, as a full disk would,
  // while HDF5 is writing the (incompressible) datasets.
  Dataset big = MakeDataset(2, 10, 1000, 8, 4);
  Rng rng(3);
  for (auto& x : big.observations) x = static_cast<float>(rng.Normal());
  for (auto& x : big.actions) x = static_cast<float>(rng.Normal());
  const std::string fresh = File("fresh.h5"), old = File("old.h5");
  const Dataset small = MakeDataset();
  SaveDataset(small, old);

  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  if (saved.rlim_max != RLIM_INFINITY && saved.rlim_max < (1u << 20)) GTEST_SKIP() << "hard file-size limit too low";
  rlimit limited = saved;
  limited.rlim_cur = 64 * 1024;
  auto* previous = signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
  const std::string fresh_error = ErrorOf([&] { SaveDataset(big, fresh); });
  const std::string old_error = ErrorOf([&] { SaveDataset(big, old); });
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &saved), 0);
  signal(SIGXFSZ, previous);

  EXPECT_THAT(fresh_error, HasSubstr(fresh + ".tmp"));
  EXPECT_FALSE(fs::exists(fresh));
  EXPECT_FALSE(fs::exists(fresh + ".tmp"));
  EXPECT_NE(old_error, "");
  EXPECT_FALSE(fs::exists(old + ".tmp"));
  ExpectSame(small, LoadDataset(old));  // untouched
  SaveDataset(big, fresh);              // and without the limit it works
  EXPECT_EQ(LoadDataset(fresh).size(), big.size());
}

// --- Bad files: each gives its own error, none crashes ---

TEST_F(NativeIoTest, MissingEmptyAndNonHdf5Files) {
  EXPECT_THAT(ErrorOf([&] { LoadDataset(File("absent.h5")); }), HasSubstr("absent.h5: no such file"));
  std::ofstream(File("empty.h5")).close();
  EXPECT_THAT(ErrorOf([&] { LoadDataset(File("empty.h5")); }), HasSubstr("empty.h5: cannot open as HDF5"));
  std::ofstream(File("text.h5")) << "observations,actions\n1,2\n";
  EXPECT_THAT(ErrorOf([&] { LoadDataset(File("text.h5")); }), HasSubstr("text.h5: cannot open as HDF5"));
  EXPECT_THAT(ErrorOf([&] { LoadDataset(dir_.path().string()); }), HasSubstr("is a directory"));
}

TEST_F(NativeIoTest, TruncatedFiles) {
  const std::string path = SaveBase(MakeDataset(2, 3, 200));
  const auto size = fs::file_size(path);
  for (const uintmax_t keep : {size - 1, size / 2, uintmax_t{100}, uintmax_t{7}}) {
    const std::string cut = File("cut_" + std::to_string(keep) + ".h5");
    fs::copy_file(path, cut);
    fs::resize_file(cut, keep);
    EXPECT_THAT(ErrorOf([&] { LoadDataset(cut); }), HasSubstr(cut + ": cannot open as HDF5")) << keep;
  }
}

TEST_F(NativeIoTest, WrongDtype) {
  const Dataset d = MakeDataset();
  const std::string path = SaveBase(d);
  H5Writer(path, true).VlenStrings("observations", "x", {16, 3});
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path); }),
              HasSubstr(path + ": observations: has dtype class string; expected a numeric"));
  const std::string path2 = SaveBase(d, "float_ids.h5");
  H5Writer(path2, true).F64("demonstrator", std::vector<double>(16, 0.0), {16});
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path2); }), HasSubstr("demonstrator: has dtype class float; expected an integer"));
}

TEST_F(NativeIoTest, MissingDatasetOrAttribute) {
  const Dataset d = MakeDataset();
  const std::string path = SaveBase(d);
  H5Writer(path, true).Delete("actions");
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path); }), HasSubstr(path + ": actions: missing dataset"));

  const std::string no_format = SaveBase(d, "no_format.h5");
  H5Writer(no_format, true).DeleteAttr("/", "format");
  EXPECT_THAT(ErrorOf([&] { LoadDataset(no_format); }), HasSubstr("not a vild demonstration file"));

  const std::string future = SaveBase(d, "future.h5");
  H5Writer(future, true).AttrInt("/", "format_version", 2);
  EXPECT_THAT(ErrorOf([&] { LoadDataset(future); }), HasSubstr("format_version 2 is not supported"));

  const std::string no_env = SaveBase(d, "no_env.h5");
  H5Writer(no_env, true).DeleteAttr("/", "env_id");
  EXPECT_THAT(ErrorOf([&] { LoadDataset(no_env); }), HasSubstr("missing root attribute 'env_id'"));

  const std::string bad_json = SaveBase(d, "bad_json.h5");
  H5Writer(bad_json, true).AttrString("/", "demonstrators", "[{\"name\": ");
  EXPECT_THAT(ErrorOf([&] { LoadDataset(bad_json); }), HasSubstr("attribute 'demonstrators': not valid JSON"));

  const std::string fewer = SaveBase(d, "fewer.h5");
  H5Writer(fewer, true).AttrString("/", "demonstrators", "[{\"name\": \"a\"}]");
  EXPECT_THAT(ErrorOf([&] { LoadDataset(fewer); }),
              HasSubstr("lists 1 demonstrators, but num_demonstrators is 2"));
}

TEST_F(NativeIoTest, NaNNamesDatasetAndIndex) {
  Dataset d = MakeDataset();
  const std::string path = SaveBase(d);
  d.observations[5 * 3 + 1] = NAN;
  H5Writer(path, true).F32("observations", d.observations, {16, 3});
  EXPECT_EQ(ErrorOf([&] { LoadDataset(path); }), path + ": observations[5][1]: NaN");
}

// Issue 32.1: a declared shape of (2^31, 3), chunked and never written, is refused before anything is allocated.
TEST_F(NativeIoTest, AHugeDeclaredShapeIsAnErrorNamingTheShapeNotBadAlloc) {
  const std::string path = SaveBase(MakeDataset());
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Ldelete(f, "observations", H5P_DEFAULT);
    const hsize_t dims[2] = {hsize_t{1} << 31, 3}, chunk[2] = {1024, 3};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 2, chunk);
    const hid_t d = H5Dcreate2(f, "observations", H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    H5Dclose(d);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Fclose(f);
  }
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path); }),
              HasSubstr(path + ": observations: declares shape (2147483648, 3) but the file stores none of its data"));
}

// Issue 32.9: the file's values in messages, not HDF5's conversions of them.
TEST_F(NativeIoTest, AnInt64IdOf2To40IsReportedAs1099511627776) {
  Dataset d = MakeDataset();
  const std::string path = SaveBase(d);
  std::vector<int64_t> ids(d.demonstrator.begin(), d.demonstrator.end());
  ids[7] = int64_t{1} << 40;
  H5Writer(path, true).I64("demonstrator", ids, {16});
  EXPECT_EQ(ErrorOf([&] { LoadDataset(path); }),
            path + ": demonstrator: [7] = 1099511627776 is outside the 32-bit integer range");
}

TEST_F(NativeIoTest, AFiniteDouble1e300IsReportedAs1e300NotInf) {
  Dataset d = MakeDataset();
  const std::string path = SaveBase(d);
  std::vector<double> obs(d.observations.begin(), d.observations.end());
  obs[5 * 3 + 2] = 1e300;
  H5Writer(path, true).F64("observations", obs, {16, 3});
  EXPECT_EQ(ErrorOf([&] { LoadDataset(path); }),
            path + ": observations: [5, 2] = 1.0000000000000001e+300 is outside the float32 range (|x| <= 3.4e38)");
}

// Issue 32.10: every array is checksummed (HDF5's Fletcher-32), so zeroed bytes inside the data fail the load.
TEST_F(NativeIoTest, EveryDatasetCarriesTheFletcher32Filter) {
  const std::string path = SaveBase(MakeDataset());  // 16 rows: small datasets too
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* name : {"observations", "actions", "next_observations", "demonstrator", "episode", "step",
                           "terminated", "truncated", "rewards"}) {
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    const hid_t dcpl = H5Dget_create_plist(d);
    unsigned flags = 0;
    size_t nelmts = 0;
    EXPECT_GE(H5Pget_filter_by_id2(dcpl, H5Z_FILTER_FLETCHER32, &flags, &nelmts, nullptr, 0, nullptr, nullptr), 0)
        << name;
    H5Pclose(dcpl);
    H5Dclose(d);
  }
  H5Fclose(f);
}

TEST_F(NativeIoTest, Zeroing32KiBInsideTheRewardsIsDetectedNotReadAsZeros) {
  Dataset d = MakeDataset(2, 40, 100);  // 8000 rows: rewards are 64 KB of doubles
  for (size_t i = 0; i < d.rewards.size(); ++i) d.rewards[i] = 1.0 + 1e-3 * static_cast<double>(i);
  const std::string path = SaveBase(d);
  haddr_t offset = 0;
  hsize_t stored = 0;
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "rewards", H5P_DEFAULT);
    const hsize_t origin[1] = {0};
    unsigned mask = 0;
    ASSERT_GE(H5Dget_chunk_info_by_coord(ds, origin, &mask, &offset, &stored), 0);
    H5Dclose(ds);
    H5Fclose(f);
  }
  ASSERT_GT(stored, 64u);
  {
    std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
    const size_t n = std::min<size_t>(32 * 1024, static_cast<size_t>(stored) - 16);
    io.seekp(static_cast<std::streamoff>(offset + 8));
    const std::vector<char> zeros(n, 0);
    io.write(zeros.data(), static_cast<std::streamsize>(n));
  }
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path); }), HasSubstr(path + ": rewards: cannot read"));
}

TEST_F(NativeIoTest, DemonstratorIdGap) {
  Dataset d = MakeDataset(3, 1, 4);  // rows 0..3 k=0, 4..7 k=1, 8..11 k=2
  const std::string path = SaveBase(d);
  for (int i = 4; i < 8; ++i) d.demonstrator[i] = 2;
  H5Writer(path, true).I32("demonstrator", d.demonstrator, {12});
  EXPECT_EQ(ErrorOf([&] { LoadDataset(path); }), path + ": demonstrator 1 ('demo_1') has no rows");
}

TEST_F(NativeIoTest, ZeroLength) {
  const std::string path = SaveBase(MakeDataset());
  {
    H5Writer w(path, true);
    w.F32("observations", {}, {0, 3});
    w.F32("actions", {}, {0, 2});
    w.F32("next_observations", {}, {0, 3});
    w.I32("demonstrator", {}, {0});
    w.I32("episode", {}, {0});
    w.I32("step", {}, {0});
    w.U8("terminated", {}, {0});
    w.U8("truncated", {}, {0});
    w.F64("rewards", {}, {0});
  }
  EXPECT_EQ(ErrorOf([&] { LoadDataset(path); }), path + ": no transitions (N = 0)");
}

TEST_F(NativeIoTest, ShapesMustMatchTheAttributes) {
  const std::string path = SaveBase(MakeDataset());
  H5Writer(path, true).F32("actions", std::vector<float>(16 * 5, 0.0f), {16, 5});
  EXPECT_THAT(ErrorOf([&] { LoadDataset(path); }), HasSubstr(path + ": actions: shape (16, 5), expected (16, 2)"));
  const std::string rows = SaveBase(MakeDataset(), "rows.h5");
  H5Writer(rows, true).I32("step", std::vector<int32_t>(15, 0), {15});
  EXPECT_THAT(ErrorOf([&] { LoadDataset(rows); }), HasSubstr(rows + ": step: shape (15,), expected (16,)"));
}

TEST_F(NativeIoTest, DimsMustMatchTheRegisteredEnv) {
  Dataset d = MakeDataset(2, 1, 3, 2, 1);  // obs 2, act 1; Pendulum-v0 has obs 3, act 1
  d.meta.env_id = "NotRegistered-v0";
  const std::string path = SaveBase(d);
  EXPECT_NO_THROW(LoadDataset(path));  // an unknown env: only the file's own consistency is checked
  H5Writer(path, true).AttrString("/", "env_id", "Pendulum-v0");
  EXPECT_EQ(ErrorOf([&] { LoadDataset(path); }), path + ": obs_dim 2 does not match Pendulum-v0 (3)");
}

TEST_F(NativeIoTest, BadFlagsAndEpisodeEnds) {
  Dataset d = MakeDataset();
  const std::string path = SaveBase(d);
  std::vector<uint8_t> flags = d.terminated;
  flags[3] = 2;
  H5Writer(path, true).U8("terminated", flags, {16});
  EXPECT_EQ(ErrorOf([&] { LoadDataset(path); }), path + ": terminated[3]: 2 (must be 0 or 1)");
  const std::string open_end = SaveBase(d, "open_end.h5");
  flags = d.truncated;
  flags[7] = 0;
  H5Writer(open_end, true).U8("truncated", flags, {16});
  EXPECT_THAT(ErrorOf([&] { LoadDataset(open_end); }), HasSubstr("episode 1 (rows 4..7) has no end"));
}

}  // namespace
}  // namespace vild::data
