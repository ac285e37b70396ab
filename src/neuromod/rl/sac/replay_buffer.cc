#include "neuromod/rl/sac/replay_buffer.h"

#include <algorithm>
#include <cstring>
#include <istream>
#include <ostream>

#include "neuromod/core/error.h"

namespace neuromod::rl::sac {
namespace {
using internal::Concat;

template <class T>
void Write(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <class T>
T Read(std::istream& in) {
  T value{};
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
  return value;
}
}  // namespace

ReplayBuffer::ReplayBuffer(int64_t obs_dim, int64_t action_dim, int64_t capacity)
    : obs_dim_(obs_dim), action_dim_(action_dim), capacity_(capacity) {
  if (obs_dim <= 0 || action_dim <= 0 || capacity <= 0) {
    throw UsageError(Concat("ReplayBuffer: dimensions and capacity must be positive; got obs ",
                            obs_dim, ", action ", action_dim, ", capacity ", capacity));
  }
}

void ReplayBuffer::Reserve(int64_t rows) {
  rows = std::min(rows, capacity_);
  if (rows <= allocated_) return;
  const auto n = static_cast<size_t>(rows);
  obs_.resize(n * static_cast<size_t>(obs_dim_));
  next_obs_.resize(n * static_cast<size_t>(obs_dim_));
  actions_.resize(n * static_cast<size_t>(action_dim_));
  rewards_.resize(n);
  terminals_.resize(n);
  allocated_ = rows;
}

void ReplayBuffer::Add(std::span<const float> obs, std::span<const float> action, float reward,
                       bool terminal, std::span<const float> next_obs) {
  if (static_cast<int64_t>(obs.size()) != obs_dim_ ||
      static_cast<int64_t>(next_obs.size()) != obs_dim_ ||
      static_cast<int64_t>(action.size()) != action_dim_) {
    throw UsageError(Concat("ReplayBuffer::Add: expected obs/next_obs of ", obs_dim_,
                            " and action of ", action_dim_, " values; got ", obs.size(), ", ",
                            next_obs.size(), ", ", action.size()));
  }
  if (top_ >= allocated_) Reserve(std::max<int64_t>(1024, 2 * allocated_));
  std::copy(obs.begin(), obs.end(), obs_.begin() + top_ * obs_dim_);
  std::copy(next_obs.begin(), next_obs.end(), next_obs_.begin() + top_ * obs_dim_);
  std::copy(action.begin(), action.end(), actions_.begin() + top_ * action_dim_);
  rewards_[static_cast<size_t>(top_)] = reward;
  terminals_[static_cast<size_t>(top_)] = terminal ? 1.0f : 0.0f;
  top_ = (top_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

void ReplayBuffer::Clear() {
  top_ = 0;
  size_ = 0;
}

void ReplayBuffer::SampleIndices(Rng& rng, std::span<int64_t> out) const {
  if (size_ == 0) throw UsageError("ReplayBuffer::SampleIndices: the buffer is empty");
  for (auto& i : out) i = static_cast<int64_t>(rng.Below(static_cast<uint64_t>(size_)));
}

void ReplayBuffer::Gather(std::span<const int64_t> indices, float* obs, float* action,
                          float* reward, float* terminal, float* next_obs) const {
  const auto od = static_cast<size_t>(obs_dim_), ad = static_cast<size_t>(action_dim_);
  for (size_t k = 0; k < indices.size(); ++k) {
    const auto i = static_cast<size_t>(indices[k]);
    if (obs) std::memcpy(obs + k * od, obs_.data() + i * od, od * sizeof(float));
    if (next_obs) std::memcpy(next_obs + k * od, next_obs_.data() + i * od, od * sizeof(float));
    if (action) std::memcpy(action + k * ad, actions_.data() + i * ad, ad * sizeof(float));
    if (reward) reward[k] = rewards_[i];
    if (terminal) terminal[k] = terminals_[i];
  }
}

void ReplayBuffer::Save(std::ostream& out) const {
  Write(out, obs_dim_);
  Write(out, action_dim_);
  Write(out, capacity_);
  Write(out, top_);
  Write(out, size_);
  const auto rows = static_cast<size_t>(size_);
  auto block = [&](const std::vector<float>& v, int64_t dim) {
    out.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(rows * static_cast<size_t>(dim) * sizeof(float)));
  };
  block(obs_, obs_dim_);
  block(actions_, action_dim_);
  block(rewards_, 1);
  block(terminals_, 1);
  block(next_obs_, obs_dim_);
}

void ReplayBuffer::Load(std::istream& in) {
  const auto od = Read<int64_t>(in), ad = Read<int64_t>(in), cap = Read<int64_t>(in);
  const auto top = Read<int64_t>(in), size = Read<int64_t>(in);
  if (!in || od != obs_dim_ || ad != action_dim_ || cap != capacity_ || size < 0 || size > cap ||
      top < 0 || top >= cap || (size < cap && top != size % cap)) {
    throw RuntimeFailure("ReplayBuffer::Load: the checkpoint does not match this buffer");
  }
  Reserve(size);
  const auto rows = static_cast<size_t>(size);
  auto block = [&](std::vector<float>& v, int64_t dim) {
    in.read(reinterpret_cast<char*>(v.data()),
            static_cast<std::streamsize>(rows * static_cast<size_t>(dim) * sizeof(float)));
  };
  block(obs_, obs_dim_);
  block(actions_, action_dim_);
  block(rewards_, 1);
  block(terminals_, 1);
  block(next_obs_, obs_dim_);
  if (!in) throw RuntimeFailure("ReplayBuffer::Load: the checkpoint is truncated");
  top_ = top;
  size_ = size;
}

}  // namespace neuromod::rl::sac
