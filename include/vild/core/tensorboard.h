#pragma once
// TensorBoard event files written without TensorFlow, so that `tensorboard --logdir RUN` shows a run's scalars.
// The format (TensorFlow's tfevents): a sequence of records, each
//   uint64 length (little endian) | uint32 masked CRC-32C of the length | data | uint32 masked CRC-32C of the data,
// where data is a serialised tensorflow.Event protocol buffer (event.proto: wall_time = 1 double, step = 2 int64,
// file_version = 3 string, summary = 5 Summary, session_log = 6 SessionLog; summary.proto: Summary.value = 1,
// Value.tag = 1 string, Value.simple_value = 2 float) and the mask is ((crc >> 15) | (crc << 17)) + 0xa282ead8.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace vild {

// CRC-32C (Castagnoli, reflected polynomial 0x82f63b78), as TensorFlow's record checksums use; "123456789" gives
// 0xe3069283.
uint32_t Crc32c(const void* data, size_t n);
uint32_t MaskedCrc32c(const void* data, size_t n);

class TensorBoardWriter {
 public:
  // Creates `<dir>/events.out.tfevents.<unix seconds>.<host>.<pid>.vild` and writes its file_version event
  // ("brain.Event:2"). Throws std::runtime_error naming the file when it cannot be created.
  explicit TensorBoardWriter(const std::string& dir);
  ~TensorBoardWriter();
  TensorBoardWriter(const TensorBoardWriter&) = delete;
  TensorBoardWriter& operator=(const TensorBoardWriter&) = delete;

  // A resumed run restarting at `step`: a SessionLog START event, on which TensorBoard drops what earlier files
  // logged after `step` (the rows the resume discards from progress.csv too).
  void SessionStart(int64_t step);
  // One event with a scalar per (tag, value) at `step` (values stored as float, as TensorBoard's simple_value is);
  // non-finite values are left out. Flushed at once, so a killed run loses at most the record being written, which
  // TensorBoard's reader skips.
  void Scalars(int64_t step, const std::vector<std::pair<std::string, double>>& values);
  const std::string& path() const { return path_; }

 private:
  void WriteEvent(const std::string& event);
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace vild
