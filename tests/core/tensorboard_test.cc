// TensorBoard records: CRC-32C's check value, the record framing (length, masked CRCs) and the protocol-buffer
// bytes of a scalar event, read back here; tests/cli/tensorboard_test.py reads a real run's file independently.
#include "vild/core/tensorboard.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "../data/h5_writer.h"

namespace vild {
namespace {

namespace fs = std::filesystem;

TEST(Crc32cTest, CheckValueOf123456789IsE3069283) {
  EXPECT_EQ(Crc32c("123456789", 9), 0xe3069283u);
  EXPECT_EQ(Crc32c("", 0), 0u);
  const uint32_t c = 0xe3069283u;
  EXPECT_EQ(MaskedCrc32c("123456789", 9), ((c >> 15) | (c << 17)) + 0xa282ead8u);
}

std::vector<std::string> Records(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> out;
  size_t pos = 0;
  while (pos + 12 <= bytes.size()) {
    uint64_t n = 0;
    uint32_t len_crc = 0, data_crc = 0;
    std::memcpy(&n, bytes.data() + pos, 8);
    std::memcpy(&len_crc, bytes.data() + pos + 8, 4);
    EXPECT_EQ(len_crc, MaskedCrc32c(bytes.data() + pos, 8));
    const std::string data = bytes.substr(pos + 12, n);
    std::memcpy(&data_crc, bytes.data() + pos + 12 + n, 4);
    EXPECT_EQ(data_crc, MaskedCrc32c(data.data(), data.size()));
    out.push_back(data);
    pos += 12 + n + 4;
  }
  EXPECT_EQ(pos, bytes.size());
  return out;
}

TEST(TensorBoardWriterTest, ThreeRecordsFileVersionSessionStartAndOneScalarOf2p5AtStep1000) {
  testing_util::TempDir dir("tensorboard");
  std::string path;
  {
    TensorBoardWriter w(dir.path().string());
    path = w.path();
    w.SessionStart(7);
    w.Scalars(1000, {{"eval/mean_reward", 2.5}, {"dropped", NAN}});
  }
  EXPECT_EQ(fs::path(path).filename().string().rfind("events.out.tfevents.", 0), 0u);
  const std::vector<std::string> r = Records(path);
  ASSERT_EQ(r.size(), 3u);
  // Each event: 0x09 + 8-byte wall time, 0x10 + step varint, then the payload.
  EXPECT_EQ(r[0][0], '\x09');
  EXPECT_EQ(r[0].substr(9), std::string("\x10\x00\x1a\x0d", 4) + "brain.Event:2");
  EXPECT_EQ(r[1].substr(9), std::string("\x10\x07\x32\x02\x08\x01", 6));  // step 7, session_log {status: START}
  std::string value = std::string("\x0a\x10", 2) + "eval/mean_reward" + "\x15";
  const float v = 2.5f;
  value.append(reinterpret_cast<const char*>(&v), 4);
  const std::string summary = std::string("\x0a", 1) + static_cast<char>(value.size()) + value;
  EXPECT_EQ(r[2].substr(9), std::string("\x10\xe8\x07\x2a", 4) + static_cast<char>(summary.size()) + summary);
}

}  // namespace
}  // namespace vild
