// A transition replay buffer for off-policy RL (SAC; PEARL's per-task buffers, thesis §4.3.3,
// Algorithm 2 lines 1 and 7). Re-implemented after rlkit's `SimpleReplayBuffer`
// (katerakelly/oyster 44e20fd, `rlkit/data_management/simple_replay_buffer.py`):
//   - a ring of `capacity` transitions (obs, action, reward, terminal, next_obs): once full, a new
//     transition overwrites the oldest (`top` wraps around, `size` stays at capacity);
//   - `SampleIndices` draws uniformly with replacement from [0, size) (np.random.randint);
//   - `Clear` empties it (PEARL clears a task's encoder buffer before collecting for it).
// Storage grows geometrically up to `capacity` (rlkit preallocates 10^6 rows per task, which
// would be gigabytes for PEARL's 100 tasks); growth happens in Add, at most log2(capacity)
// times over a run, never per sampled batch.
#ifndef NEUROMOD_RL_SAC_REPLAY_BUFFER_H_
#define NEUROMOD_RL_SAC_REPLAY_BUFFER_H_

#include <cstdint>
#include <iosfwd>
#include <span>
#include <vector>

#include "neuromod/core/rng.h"

namespace neuromod::rl::sac {

class ReplayBuffer {
 public:
  ReplayBuffer(int64_t obs_dim, int64_t action_dim, int64_t capacity);

  void Add(std::span<const float> obs, std::span<const float> action, float reward, bool terminal,
           std::span<const float> next_obs);
  void Clear();

  int64_t size() const { return size_; }
  int64_t top() const { return top_; }
  int64_t capacity() const { return capacity_; }
  int64_t obs_dim() const { return obs_dim_; }
  int64_t action_dim() const { return action_dim_; }

  // `out.size()` indices uniform in [0, size()), with replacement; size() must be > 0.
  void SampleIndices(Rng& rng, std::span<int64_t> out) const;
  // Copies the rows `indices` into caller buffers of indices.size() × dim floats each (any of
  // the pointers may be null to skip that field).
  void Gather(std::span<const int64_t> indices, float* obs, float* action, float* reward,
              float* terminal, float* next_obs) const;

  std::span<const float> obs(int64_t i) const { return Row(obs_, obs_dim_, i); }
  std::span<const float> action(int64_t i) const { return Row(actions_, action_dim_, i); }
  std::span<const float> next_obs(int64_t i) const { return Row(next_obs_, obs_dim_, i); }
  float reward(int64_t i) const { return rewards_[static_cast<size_t>(i)]; }
  float terminal(int64_t i) const { return terminals_[static_cast<size_t>(i)]; }

  // Binary checkpoint of the contents (dimensions, top, size, rows).
  void Save(std::ostream& out) const;
  void Load(std::istream& in);

 private:
  static std::span<const float> Row(const std::vector<float>& v, int64_t dim, int64_t i) {
    return {v.data() + i * dim, static_cast<size_t>(dim)};
  }
  void Reserve(int64_t rows);

  int64_t obs_dim_;
  int64_t action_dim_;
  int64_t capacity_;
  int64_t allocated_ = 0;
  int64_t top_ = 0;
  int64_t size_ = 0;
  std::vector<float> obs_, actions_, rewards_, terminals_, next_obs_;
};

}  // namespace neuromod::rl::sac

#endif  // NEUROMOD_RL_SAC_REPLAY_BUFFER_H_
