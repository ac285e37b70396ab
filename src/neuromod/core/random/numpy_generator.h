// Bit-exact re-implementation of the parts of numpy.random that Gymnasium environments use.
//
// Gymnasium seeds an environment with `Generator(PCG64(SeedSequence(seed)))`
// (gymnasium/utils/seeding.py); Farama Minigrid's CrossingEnv then draws its layout with
// `shuffle` of a Python list and `choice(range(a, b))` (thesis §5.5.2 and §5.9.4: MG10 tasks are
// Minigrid layouts identified by seeds 860/861; Farama-Foundation/Minigrid 9092872,
// `minigrid/envs/crossing.py`; facts in docs/reference/minigrid.md §1.2).
// To reproduce those layouts bit for bit this file implements, after numpy 1.24:
//   - SeedSequence: entropy words hashed into a 4-word pool, pool hashed into state words
//     (numpy/random/bit_generator.pyx);
//   - PCG64: 128-bit LCG with XSL-RR output; seeded with 4 SeedSequence words (state, increment)
//     as pcg64_set_seed does; next_uint32 returns the low half of a fresh 64-bit output and
//     buffers the high half for the next call (numpy/random/src/pcg64/pcg64.h);
//   - Generator.integers (int64, half-open) via Lemire's bounded method, including the
//     no-draw case for a range of one value; shuffle of a list (random_interval, masked
//     rejection); choice(range(a, b)) = a + integers(0, b - a); random() doubles.
// The state is a plain value (copyable, no allocation), so it can be checkpointed.
#ifndef NEUROMOD_CORE_RANDOM_NUMPY_GENERATOR_H_
#define NEUROMOD_CORE_RANDOM_NUMPY_GENERATOR_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

namespace neuromod {

// numpy.random.SeedSequence with an integer (or integer-list) entropy and optional spawn key.
class NumpySeedSequence {
 public:
  static constexpr int kPoolSize = 4;

  // SeedSequence(entropy) for a non-negative integer entropy < 2^64.
  explicit NumpySeedSequence(uint64_t entropy);
  // SeedSequence(entropy) where `entropy_words` are its 32-bit little-endian words (numpy splits
  // an integer, or each element of a list of integers, into such words), and `spawn_key` the
  // SeedSequence's spawn_key words.
  NumpySeedSequence(std::span<const uint32_t> entropy_words,
                    std::span<const uint32_t> spawn_key = {});

  // generate_state(out.size(), np.uint32).
  void GenerateState(std::span<uint32_t> out) const;
  // generate_state(out.size(), np.uint64): pairs of 32-bit words, low word first.
  void GenerateState64(std::span<uint64_t> out) const;

  const std::array<uint32_t, kPoolSize>& pool() const { return pool_; }

 private:
  // Word i of generate_state, advancing the running hash constant.
  uint32_t StateWord(size_t i, uint32_t& hash_const) const;

  std::array<uint32_t, kPoolSize> pool_{};
};

// numpy.random.PCG64 (PCG XSL-RR 128/64) with numpy's 32-bit output buffering.
class NumpyPcg64 {
 public:
  // Everything that determines the future output (what numpy's `bit_generator.state` holds).
  struct State {
    __uint128_t state = 0;
    __uint128_t inc = 0;
    bool has_uint32 = false;
    uint32_t uinteger = 0;
    bool operator==(const State&) const = default;
  };

  // PCG64(seed) == PCG64(SeedSequence(seed)).
  explicit NumpyPcg64(uint64_t seed) : NumpyPcg64(NumpySeedSequence(seed)) {}
  explicit NumpyPcg64(const NumpySeedSequence& seed_sequence);

  uint64_t NextUint64() {
    Step();
    return Output(state_.state);
  }
  uint32_t NextUint32() {
    if (state_.has_uint32) {
      state_.has_uint32 = false;
      return state_.uinteger;
    }
    const uint64_t next = NextUint64();
    state_.has_uint32 = true;
    state_.uinteger = static_cast<uint32_t>(next >> 32);
    return static_cast<uint32_t>(next & 0xFFFFFFFFULL);
  }
  // Uniform double in [0, 1) from the top 53 bits of a 64-bit output (numpy's next_double).
  double NextDouble() {
    return static_cast<double>(NextUint64() >> 11) * (1.0 / 9007199254740992.0);
  }

  const State& state() const { return state_; }
  void set_state(const State& s) { state_ = s; }

 private:
  static constexpr __uint128_t kMultiplier =
      (static_cast<__uint128_t>(0x2360ED051FC65DA4ULL) << 64) | 0x4385DF649FCCF645ULL;

  void Step() { state_.state = state_.state * kMultiplier + state_.inc; }
  static uint64_t Output(__uint128_t s) {
    const uint64_t x = static_cast<uint64_t>(s >> 64) ^ static_cast<uint64_t>(s);
    const unsigned rot = static_cast<unsigned>(s >> 122);
    return (x >> rot) | (x << ((64 - rot) & 63));
  }

  State state_;
};

// numpy.random.Generator over PCG64, restricted to the methods Gymnasium environments use.
class NumpyGenerator {
 public:
  // np.random.default_rng(seed) == Generator(PCG64(SeedSequence(seed))).
  explicit NumpyGenerator(uint64_t seed) : bitgen_(seed) {}
  explicit NumpyGenerator(const NumpySeedSequence& seed_sequence) : bitgen_(seed_sequence) {}

  // integers(low, high) with the default dtype int64: uniform in [low, high), high > low.
  // A range of one value returns `low` without drawing.
  int64_t Integers(int64_t low, int64_t high);
  // choice(range(a, b)): a + integers(0, b - a), b > a.
  int64_t ChoiceRange(int64_t a, int64_t b) { return a + Integers(0, b - a); }
  // random(): uniform double in [0, 1).
  double Random() { return bitgen_.NextDouble(); }
  // Uniform in [0, max] by masked rejection (numpy's random_interval, used by shuffle).
  uint64_t RandomInterval(uint64_t max);

  // shuffle(x) of a Python list (or along axis 0): for i = n-1 .. 1, swap x[i] with
  // x[random_interval(i)].
  template <class T>
  void Shuffle(std::span<T> x) {
    for (size_t i = x.size(); i-- > 1;) {
      const auto j = static_cast<size_t>(RandomInterval(i));
      using std::swap;
      swap(x[i], x[j]);
    }
  }

  NumpyPcg64& bit_generator() { return bitgen_; }
  const NumpyPcg64& bit_generator() const { return bitgen_; }

 private:
  NumpyPcg64 bitgen_;
};

}  // namespace neuromod

#endif  // NEUROMOD_CORE_RANDOM_NUMPY_GENERATOR_H_
