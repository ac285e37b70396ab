// Byte-equality keys for the rows that meta-RL aggregates (task_pass.h: steps with the same
// observation and action; engine_policy.h: sampling rows with the same context and observation;
// meta_objective.h: the tasks' merged pre-update rows): FNV-1a over the floats' bytes, and the
// byte comparison that decides equality (the hash only picks the bucket).
#ifndef NEUROMOD_SYSTEMS_METARL_ENGINE_ROW_HASH_H_
#define NEUROMOD_SYSTEMS_METARL_ENGINE_ROW_HASH_H_

#include <cstdint>
#include <cstring>
#include <unordered_map>

namespace neuromod::metarl {

inline constexpr uint64_t kRowHashSeed = 1469598103934665603ull;  // FNV-1a offset basis

// Continues the FNV-1a hash `h` over the bytes of n floats.
inline uint64_t HashFloats(uint64_t h, const float* p, int64_t n) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(p);
  for (size_t i = 0; i < static_cast<size_t>(n) * sizeof(float); ++i) {
    h = (h ^ bytes[i]) * 1099511628211ull;
  }
  return h;
}

inline bool SameFloats(const float* a, const float* b, int64_t n) {
  return std::memcmp(a, b, static_cast<size_t>(n) * sizeof(float)) == 0;
}

// The group of a row among the groups seen so far: `seen` maps a key's hash to the groups with
// that hash, `same(g)` compares the row with group g's representative. A row that matches none
// starts group `next`, recorded under `hash` (the caller stores its representative). Returns the
// row's group.
template <typename Same>
int64_t FindOrAddRow(std::unordered_multimap<uint64_t, int64_t>& seen, uint64_t hash, int64_t next,
                     Same&& same) {
  for (auto [it, last] = seen.equal_range(hash); it != last; ++it) {
    if (same(it->second)) return it->second;
  }
  seen.emplace(hash, next);
  return next;
}

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_ENGINE_ROW_HASH_H_
