#include "neuromod/core/random/numpy_generator.h"

#include "neuromod/core/error.h"

namespace neuromod {
namespace {

// Constants of numpy's SeedSequence (numpy/random/bit_generator.pyx).
constexpr uint32_t kInitA = 0x43b0d7e5U;
constexpr uint32_t kMultA = 0x931e8875U;
constexpr uint32_t kInitB = 0x8b51f9ddU;
constexpr uint32_t kMultB = 0x58f38dedU;
constexpr uint32_t kMixMultL = 0xca01f9ddU;
constexpr uint32_t kMixMultR = 0x4973f715U;
constexpr int kXShift = 16;

uint32_t HashMix(uint32_t value, uint32_t& hash_const) {
  value ^= hash_const;
  hash_const *= kMultA;
  value *= hash_const;
  value ^= value >> kXShift;
  return value;
}

uint32_t Mix(uint32_t x, uint32_t y) {
  uint32_t result = kMixMultL * x - kMixMultR * y;
  result ^= result >> kXShift;
  return result;
}

// Lemire's bounded method on 32-bit draws; rng = range - 1, rng < 0xFFFFFFFF.
uint32_t BoundedLemire32(NumpyPcg64& bitgen, uint32_t rng) {
  const uint32_t rng_excl = rng + 1;
  uint64_t m = static_cast<uint64_t>(bitgen.NextUint32()) * rng_excl;
  auto leftover = static_cast<uint32_t>(m & 0xFFFFFFFFULL);
  if (leftover < rng_excl) {
    const uint32_t threshold = (UINT32_MAX - rng) % rng_excl;
    while (leftover < threshold) {
      m = static_cast<uint64_t>(bitgen.NextUint32()) * rng_excl;
      leftover = static_cast<uint32_t>(m & 0xFFFFFFFFULL);
    }
  }
  return static_cast<uint32_t>(m >> 32);
}

// The same on 64-bit draws; rng < 0xFFFFFFFFFFFFFFFF.
uint64_t BoundedLemire64(NumpyPcg64& bitgen, uint64_t rng) {
  const uint64_t rng_excl = rng + 1;
  __uint128_t m = static_cast<__uint128_t>(bitgen.NextUint64()) * rng_excl;
  auto leftover = static_cast<uint64_t>(m);
  if (leftover < rng_excl) {
    const uint64_t threshold = (UINT64_MAX - rng) % rng_excl;
    while (leftover < threshold) {
      m = static_cast<__uint128_t>(bitgen.NextUint64()) * rng_excl;
      leftover = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

}  // namespace

NumpySeedSequence::NumpySeedSequence(uint64_t entropy) {
  // numpy's _int_to_uint32_array: 0 -> [0]; otherwise little-endian 32-bit words.
  uint32_t words[2] = {static_cast<uint32_t>(entropy), static_cast<uint32_t>(entropy >> 32)};
  const size_t count = (entropy >> 32) != 0 ? 2 : 1;
  *this = NumpySeedSequence(std::span<const uint32_t>(words, count));
}

NumpySeedSequence::NumpySeedSequence(std::span<const uint32_t> entropy_words,
                                     std::span<const uint32_t> spawn_key) {
  // get_assembled_entropy: run entropy, zero-padded to the pool size when there is a spawn key,
  // followed by the spawn key. Read word by word instead of materialised (no allocation).
  const size_t run_size = !spawn_key.empty() && entropy_words.size() < pool_.size()
                              ? pool_.size()
                              : entropy_words.size();
  const size_t entropy_size = run_size + spawn_key.size();
  auto entropy = [&](size_t i) -> uint32_t {
    if (i < entropy_words.size()) return entropy_words[i];
    if (i < run_size) return 0U;
    return spawn_key[i - run_size];
  };

  // mix_entropy.
  uint32_t hash_const = kInitA;
  for (size_t i = 0; i < pool_.size(); ++i) {
    pool_[i] = HashMix(i < entropy_size ? entropy(i) : 0U, hash_const);
  }
  for (size_t src = 0; src < pool_.size(); ++src) {
    for (size_t dst = 0; dst < pool_.size(); ++dst) {
      if (src != dst) pool_[dst] = Mix(pool_[dst], HashMix(pool_[src], hash_const));
    }
  }
  for (size_t src = pool_.size(); src < entropy_size; ++src) {
    for (size_t dst = 0; dst < pool_.size(); ++dst) {
      pool_[dst] = Mix(pool_[dst], HashMix(entropy(src), hash_const));
    }
  }
}

void NumpySeedSequence::GenerateState(std::span<uint32_t> out) const {
  uint32_t hash_const = kInitB;
  for (size_t i = 0; i < out.size(); ++i) out[i] = StateWord(i, hash_const);
}

void NumpySeedSequence::GenerateState64(std::span<uint64_t> out) const {
  uint32_t hash_const = kInitB;
  for (size_t i = 0; i < out.size(); ++i) {
    const uint64_t lo = StateWord(2 * i, hash_const);
    const uint64_t hi = StateWord(2 * i + 1, hash_const);
    out[i] = lo | (hi << 32);
  }
}

uint32_t NumpySeedSequence::StateWord(size_t i, uint32_t& hash_const) const {
  uint32_t value = pool_[i % pool_.size()];
  value ^= hash_const;
  hash_const *= kMultB;
  value *= hash_const;
  value ^= value >> kXShift;
  return value;
}

NumpyPcg64::NumpyPcg64(const NumpySeedSequence& seed_sequence) {
  // PCG64._seed_seq: generate_state(4, uint64) -> (seed[0], seed[1], inc[0], inc[1]), high word
  // first; then pcg_setseq_128_srandom_r.
  uint64_t words[4];
  seed_sequence.GenerateState64(words);
  const __uint128_t init_state = (static_cast<__uint128_t>(words[0]) << 64) | words[1];
  const __uint128_t init_seq = (static_cast<__uint128_t>(words[2]) << 64) | words[3];
  state_.state = 0;
  state_.inc = (init_seq << 1) | 1;
  Step();
  state_.state += init_state;
  Step();
  state_.has_uint32 = false;
  state_.uinteger = 0;
}

int64_t NumpyGenerator::Integers(int64_t low, int64_t high) {
  NEUROMOD_CHECK(high > low, "NumpyGenerator::Integers: empty range [", low, ", ", high, ")");
  // _bounded_integers._rand_int64 -> random_bounded_uint64_fill with use_masked = false.
  const uint64_t rng = static_cast<uint64_t>(high) - static_cast<uint64_t>(low) - 1;
  uint64_t value = 0;
  if (rng == 0) {
    value = 0;  // no draw
  } else if (rng <= 0xFFFFFFFFULL) {
    value = rng == 0xFFFFFFFFULL ? bitgen_.NextUint32()
                                 : BoundedLemire32(bitgen_, static_cast<uint32_t>(rng));
  } else {
    value = rng == UINT64_MAX ? bitgen_.NextUint64() : BoundedLemire64(bitgen_, rng);
  }
  return static_cast<int64_t>(static_cast<uint64_t>(low) + value);
}

uint64_t NumpyGenerator::RandomInterval(uint64_t max) {
  if (max == 0) return 0;
  uint64_t mask = max;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  mask |= mask >> 32;
  uint64_t value = 0;
  if (max <= 0xFFFFFFFFULL) {
    while ((value = (bitgen_.NextUint32() & mask)) > max) {
    }
  } else {
    while ((value = (bitgen_.NextUint64() & mask)) > max) {
    }
  }
  return value;
}

}  // namespace neuromod
