// numpy's legacy `np.random.RandomState`, bit for bit, for integer seeds.
//
// The reference CT-graph (soltoggio/CT-graph `dev` f370c19, `gym_CTgraph/CTgraph_images.py` and
// `CTgraph_env.py`; docs/reference/ctgraph.md §1.4–1.5, §1.8) draws its image dataset and its
// default goal path from `RandomState(seed)`, so reproducing those datasets exactly needs numpy's
// stream:
//   - seeding: MT19937 `init_genrand(seed)` (Matsumoto & Nishimura 2002), as numpy's
//     `_legacy_seeding` does for an integer seed in [0, 2^32);
//   - `randint(low, high)`: the range rng = high - low - 1 is drawn by masked rejection
//     sampling (smallest all-ones mask >= rng) on 32-bit outputs when rng < 2^32, and on 64-bit
//     outputs (two 32-bit draws, first one high) otherwise; rng == 0 consumes nothing;
//   - `random_sample`: 53-bit double from two 32-bit draws ((a >> 5) * 2^26 + (b >> 6)) / 2^53;
//   - `standard_normal`: the legacy polar (Marsaglia) method with one cached value.
// This is a value type with no global state; `state()`/`set_state()` mirror numpy's
// `get_state()` for checkpoints.
#ifndef NEUROMOD_CORE_RANDOM_NUMPY_RANDOM_STATE_H_
#define NEUROMOD_CORE_RANDOM_NUMPY_RANDOM_STATE_H_

#include <array>
#include <cstdint>
#include <span>

namespace neuromod {

class NumpyRandomState {
 public:
  static constexpr int kStateSize = 624;

  // numpy's full legacy state, as `RandomState.get_state()` returns it.
  struct State {
    std::array<uint32_t, kStateSize> key{};
    int pos = kStateSize;
    bool has_gauss = false;
    double gauss = 0.0;
  };

  // `RandomState(seed)`; numpy accepts integer seeds in [0, 2^32 - 1].
  explicit NumpyRandomState(uint32_t seed = 0) { Seed(seed); }

  // `RandomState.seed(seed)`: re-initialises the generator and clears the cached normal.
  void Seed(uint32_t seed);

  // One raw 32-bit MT19937 output (tempered).
  uint32_t NextUInt32() {
    if (state_.pos == kStateSize) Regenerate();
    uint32_t y = state_.key[static_cast<size_t>(state_.pos++)];
    y ^= y >> 11;
    y ^= (y << 7) & 0x9d2c5680U;
    y ^= (y << 15) & 0xefc60000U;
    y ^= y >> 18;
    return y;
  }
  // Two 32-bit outputs, the first in the high half (numpy's legacy next_uint64).
  uint64_t NextUInt64() {
    const uint64_t hi = NextUInt32();
    return (hi << 32) | NextUInt32();
  }

  // `randint(low, high)`: one integer in [low, high); requires low < high.
  int64_t RandInt(int64_t low, int64_t high);
  // `randint(low, high, size=out.size())`, filling `out` in order.
  void RandInt(int64_t low, int64_t high, std::span<int64_t> out);
  // `random_sample()`: a double in [0, 1).
  double RandomSample();
  // `standard_normal()`.
  double StandardNormal();

  const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

 private:
  void Regenerate();
  // Draws a value in [0, range] with numpy's masked rejection.
  uint64_t BoundedMasked(uint64_t range);

  State state_;
};

}  // namespace neuromod

#endif  // NEUROMOD_CORE_RANDOM_NUMPY_RANDOM_STATE_H_
