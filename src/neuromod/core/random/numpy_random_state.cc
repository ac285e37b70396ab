#include "neuromod/core/random/numpy_random_state.h"

#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod {

namespace {
constexpr int kShift = 397;  // MT19937's middle word offset M
constexpr uint32_t kMatrixA = 0x9908b0dfU;
constexpr uint32_t kUpperMask = 0x80000000U;
constexpr uint32_t kLowerMask = 0x7fffffffU;

// The next state word from words i, i + 1 and i + M (indices already wrapped).
constexpr uint32_t Twist(uint32_t word_i, uint32_t word_next, uint32_t word_m) {
  const uint32_t y = (word_i & kUpperMask) | (word_next & kLowerMask);
  return word_m ^ (y >> 1) ^ ((y & 1U) != 0U ? kMatrixA : 0U);
}

// Smallest mask of the form 2^k - 1 that is >= value.
constexpr uint64_t SmearBits(uint64_t value) {
  value |= value >> 1;
  value |= value >> 2;
  value |= value >> 4;
  value |= value >> 8;
  value |= value >> 16;
  value |= value >> 32;
  return value;
}
}  // namespace

void NumpyRandomState::Seed(uint32_t seed) {
  state_.key[0] = seed;
  for (int i = 1; i < kStateSize; ++i) {
    const uint32_t prev = state_.key[static_cast<size_t>(i - 1)];
    state_.key[static_cast<size_t>(i)] =
        1812433253U * (prev ^ (prev >> 30)) + static_cast<uint32_t>(i);
  }
  state_.pos = kStateSize;
  state_.has_gauss = false;
  state_.gauss = 0.0;
}

void NumpyRandomState::Regenerate() {
  auto& k = state_.key;
  for (int i = 0; i < kStateSize; ++i) {
    const auto at = [&k](int j) { return k[static_cast<size_t>(j % kStateSize)]; };
    k[static_cast<size_t>(i)] = Twist(at(i), at(i + 1), at(i + kShift));
  }
  state_.pos = 0;
}

uint64_t NumpyRandomState::BoundedMasked(uint64_t range) {
  const uint64_t mask = SmearBits(range);
  if (range <= 0xFFFFFFFFULL) {
    uint64_t value;
    do {
      value = NextUInt32() & mask;
    } while (value > range);
    return value;
  }
  uint64_t value;
  do {
    value = NextUInt64() & mask;
  } while (value > range);
  return value;
}

int64_t NumpyRandomState::RandInt(int64_t low, int64_t high) {
  if (low >= high) {
    throw UsageError(
        internal::Concat("NumpyRandomState::RandInt: low (", low, ") must be < high (", high, ")"));
  }
  const uint64_t range = static_cast<uint64_t>(high) - static_cast<uint64_t>(low) - 1U;
  if (range == 0) return low;
  return static_cast<int64_t>(static_cast<uint64_t>(low) + BoundedMasked(range));
}

void NumpyRandomState::RandInt(int64_t low, int64_t high, std::span<int64_t> out) {
  for (auto& v : out) v = RandInt(low, high);
}

double NumpyRandomState::RandomSample() {
  const uint32_t a = NextUInt32() >> 5;
  const uint32_t b = NextUInt32() >> 6;
  return (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) / 9007199254740992.0;
}

double NumpyRandomState::StandardNormal() {
  if (state_.has_gauss) {
    const double cached = state_.gauss;
    state_.has_gauss = false;
    state_.gauss = 0.0;
    return cached;
  }
  double x1;
  double x2;
  double r2;
  do {
    x1 = 2.0 * RandomSample() - 1.0;
    x2 = 2.0 * RandomSample() - 1.0;
    r2 = x1 * x1 + x2 * x2;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double f = std::sqrt(-2.0 * std::log(r2) / r2);
  state_.gauss = f * x1;
  state_.has_gauss = true;
  return f * x2;
}

}  // namespace neuromod
