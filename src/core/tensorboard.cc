// TensorBoard event files (vild/core/tensorboard.h).
#include "vild/core/tensorboard.h"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vild {

namespace {

const std::array<uint32_t, 256>& Crc32cTable() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82f63b78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

// Protocol-buffer wire format: varints, fixed 32/64-bit little-endian fields, length-delimited fields.
void Varint(uint64_t v, std::string* out) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}
template <typename T>
void Fixed(T v, std::string* out) {  // x86-64 and aarch64 are little endian, as the format is
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out->append(b, sizeof(T));
}
void Key(int field, int wire_type, std::string* out) { Varint(static_cast<uint64_t>(field << 3 | wire_type), out); }
void Bytes(int field, const std::string& bytes, std::string* out) {
  Key(field, 2, out);
  Varint(bytes.size(), out);
  out->append(bytes);
}

// An Event with its wall_time (now) and step.
std::string EventHeader(int64_t step) {
  std::string e;
  Key(1, 1, &e);  // wall_time: double
  Fixed(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(), &e);
  Key(2, 0, &e);  // step: int64
  Varint(static_cast<uint64_t>(step), &e);
  return e;
}

}  // namespace

uint32_t Crc32c(const void* data, size_t n) {
  const auto& t = Crc32cTable();
  const auto* p = static_cast<const unsigned char*>(data);
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) c = t[(c ^ p[i]) & 0xffu] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

uint32_t MaskedCrc32c(const void* data, size_t n) {
  const uint32_t c = Crc32c(data, n);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

TensorBoardWriter::TensorBoardWriter(const std::string& dir) {
  char host[256] = "localhost";
  gethostname(host, sizeof host - 1);
  const long long now = std::chrono::duration_cast<std::chrono::seconds>(
                            std::chrono::system_clock::now().time_since_epoch()).count();
  path_ = dir + "/events.out.tfevents." + std::to_string(now) + "." + host + "." + std::to_string(getpid()) + ".vild";
  file_ = std::fopen(path_.c_str(), "ab");
  if (file_ == nullptr) throw std::runtime_error(path_ + ": cannot create the TensorBoard file: " + std::strerror(errno));
  std::string e = EventHeader(0);
  Bytes(3, "brain.Event:2", &e);  // file_version
  WriteEvent(e);
}

TensorBoardWriter::~TensorBoardWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void TensorBoardWriter::SessionStart(int64_t step) {
  std::string log;
  Key(1, 0, &log);  // SessionLog.status = START (1)
  Varint(1, &log);
  std::string e = EventHeader(step);
  Bytes(6, log, &e);
  WriteEvent(e);
}

void TensorBoardWriter::Scalars(int64_t step, const std::vector<std::pair<std::string, double>>& values) {
  std::string summary;
  for (const auto& [tag, v] : values) {
    if (!std::isfinite(v)) continue;
    std::string value;
    Bytes(1, tag, &value);  // Value.tag
    Key(2, 5, &value);      // Value.simple_value: float
    Fixed(static_cast<float>(v), &value);
    Bytes(1, value, &summary);  // Summary.value
  }
  std::string e = EventHeader(step);
  Bytes(5, summary, &e);
  WriteEvent(e);
}

void TensorBoardWriter::WriteEvent(const std::string& event) {
  std::string record;
  const uint64_t length = event.size();
  Fixed(length, &record);
  Fixed(MaskedCrc32c(record.data(), 8), &record);
  record += event;
  Fixed(MaskedCrc32c(event.data(), event.size()), &record);
  // A write error (a full disk) is not fatal for training: progress.csv is the record; the next event retries.
  if (std::fwrite(record.data(), 1, record.size(), file_) == record.size()) std::fflush(file_);
}

}  // namespace vild
