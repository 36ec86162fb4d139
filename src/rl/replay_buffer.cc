#include "vild/rl/replay_buffer.h"

#include "vild/nn/sharded.h"

#include <stdexcept>
#include <string>

namespace vild::rl {

namespace {

void WriteInt(torch::serialize::OutputArchive& archive, const std::string& key, int64_t value) {
  archive.write(key, torch::tensor({value}, torch::kInt64), /*is_buffer=*/true);
}

int64_t ReadInt(torch::serialize::InputArchive& archive, const std::string& key) {
  torch::Tensor t;
  archive.read(key, t, /*is_buffer=*/true);
  return t.item<int64_t>();
}

// Reads `key` into the first rows of `dst`, checking the saved shape.
void ReadRows(torch::serialize::InputArchive& archive, const std::string& key, torch::Tensor& dst,
              int64_t rows) {
  torch::Tensor t;  // undefined: read() must not rebind dst's storage
  archive.read(key, t, /*is_buffer=*/true);
  auto expected = dst.sizes().vec();
  expected[0] = rows;
  if (t.sizes().vec() != expected || t.scalar_type() != torch::kFloat32) {
    throw std::invalid_argument("ReplayBuffer::Load: '" + key + "' has shape " + c10::str(t.sizes()) +
                                ", expected " + c10::str(torch::IntArrayRef(expected)) + " f32");
  }
  dst.narrow(0, 0, rows).copy_(t);
}

}  // namespace

ReplayBuffer::ReplayBuffer(int64_t capacity, int64_t obs_dim, int64_t act_dim)
    : capacity_(capacity), obs_dim_(obs_dim), act_dim_(act_dim) {
  if (capacity <= 0 || obs_dim <= 0 || act_dim <= 0) {
    throw std::invalid_argument("ReplayBuffer: capacity, obs_dim and act_dim must be positive, got " +
                                std::to_string(capacity) + ", " + std::to_string(obs_dim) + ", " +
                                std::to_string(act_dim));
  }
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32);
  obs_ = torch::empty({capacity, obs_dim}, f32);
  action_ = torch::empty({capacity, act_dim}, f32);
  reward_ = torch::empty({capacity}, f32);
  next_obs_ = torch::empty({capacity, obs_dim}, f32);
  mask_ = torch::empty({capacity}, f32);
  CachePointers();
}

void ReplayBuffer::CachePointers() {
  obs_data_ = obs_.data_ptr<float>();
  action_data_ = action_.data_ptr<float>();
  reward_data_ = reward_.data_ptr<float>();
  next_obs_data_ = next_obs_.data_ptr<float>();
  mask_data_ = mask_.data_ptr<float>();
}

void ReplayBuffer::Add(const double* obs, const double* action, double reward, const double* next_obs,
                       double mask) {
  const int64_t row = position_;
  float* o = obs_data_ + row * obs_dim_;
  float* n = next_obs_data_ + row * obs_dim_;
  for (int64_t i = 0; i < obs_dim_; ++i) {
    o[i] = static_cast<float>(obs[i]);
    n[i] = static_cast<float>(next_obs[i]);
  }
  float* a = action_data_ + row * act_dim_;
  for (int64_t i = 0; i < act_dim_; ++i) a[i] = static_cast<float>(action[i]);
  reward_data_[row] = static_cast<float>(reward);
  mask_data_[row] = static_cast<float>(mask);
  position_ = (position_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
}

ReplayBatch ReplayBuffer::Sample(int64_t batch, at::Generator& gen, bool parallel) const {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::Sample: the buffer is empty");
  if (batch <= 0) {
    throw std::invalid_argument("ReplayBuffer::Sample: batch must be positive, got " + std::to_string(batch));
  }
  const torch::Tensor index = at::randint(size_, {batch}, gen, torch::kInt64);  // (B) in [0, size)
  return Gather(index, parallel);
}

ReplayBatch ReplayBuffer::Gather(const torch::Tensor& index, bool parallel) const {
  ReplayBatch b;
  // Random rows of a large buffer: the copies are cache misses, and the two state blocks are most of the bytes.
  nn::RunConcurrently(
      parallel,
      [&] {
        b.obs = obs_.index_select(0, index);        // (B, obs_dim)
        b.action = action_.index_select(0, index);  // (B, act_dim)
        b.reward = reward_.index_select(0, index);  // (B)
      },
      [&] {
        b.next_obs = next_obs_.index_select(0, index);  // (B, obs_dim)
        b.mask = mask_.index_select(0, index);          // (B)
      });
  return b;
}

void ReplayBuffer::Save(torch::serialize::OutputArchive& archive) const {
  WriteInt(archive, "capacity", capacity_);
  WriteInt(archive, "obs_dim", obs_dim_);
  WriteInt(archive, "act_dim", act_dim_);
  WriteInt(archive, "size", size_);
  WriteInt(archive, "position", position_);
  // clone(): a narrowed view would serialise the whole preallocated storage.
  archive.write("obs", obs_.narrow(0, 0, size_).clone(), true);
  archive.write("action", action_.narrow(0, 0, size_).clone(), true);
  archive.write("reward", reward_.narrow(0, 0, size_).clone(), true);
  archive.write("next_obs", next_obs_.narrow(0, 0, size_).clone(), true);
  archive.write("mask", mask_.narrow(0, 0, size_).clone(), true);
}

void ReplayBuffer::Load(torch::serialize::InputArchive& archive) {
  const int64_t capacity = ReadInt(archive, "capacity"), obs_dim = ReadInt(archive, "obs_dim"),
                act_dim = ReadInt(archive, "act_dim");
  if (capacity != capacity_ || obs_dim != obs_dim_ || act_dim != act_dim_) {
    throw std::invalid_argument("ReplayBuffer::Load: saved (capacity, obs_dim, act_dim) = (" +
                                std::to_string(capacity) + ", " + std::to_string(obs_dim) + ", " +
                                std::to_string(act_dim) + "), this buffer has (" + std::to_string(capacity_) +
                                ", " + std::to_string(obs_dim_) + ", " + std::to_string(act_dim_) + ")");
  }
  const int64_t size = ReadInt(archive, "size"), position = ReadInt(archive, "position");
  if (size < 0 || size > capacity_ || position < 0 || position >= capacity_ ||
      (size < capacity_ && position != size)) {
    throw std::invalid_argument("ReplayBuffer::Load: inconsistent size " + std::to_string(size) +
                                " and position " + std::to_string(position));
  }
  ReadRows(archive, "obs", obs_, size);
  ReadRows(archive, "action", action_, size);
  ReadRows(archive, "reward", reward_, size);
  ReadRows(archive, "next_obs", next_obs_, size);
  ReadRows(archive, "mask", mask_, size);
  size_ = size;
  position_ = position;
  CachePointers();
}

}  // namespace vild::rl
