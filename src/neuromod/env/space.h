// Observation and action space descriptions (Gymnasium's Box and Discrete).
//
// A space is a shape, an element type and bounds; a discrete space has `n` > 0 values 0..n-1. A
// box has per-element bounds `low[i] <= x[i] <= high[i]` (±infinity for unbounded elements),
// stored once when every element shares them. Observations are written by environments into
// caller-owned contiguous buffers of `space.bytes()` bytes, in row-major order of `shape`;
// continuous actions are `numel()` float32 values in the same order.
#ifndef NEUROMOD_ENV_SPACE_H_
#define NEUROMOD_ENV_SPACE_H_

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

namespace neuromod::env {

enum class DType : uint8_t { kUInt8, kFloat32 };

constexpr size_t DTypeSize(DType t) { return t == DType::kUInt8 ? 1 : 4; }
const char* DTypeName(DType t);

struct Space {
  std::vector<int64_t> shape;  // empty for a discrete space
  DType dtype = DType::kFloat32;
  // Box bounds: one value shared by every element, or numel() values.
  std::vector<double> low;
  std::vector<double> high;
  int64_t n = 0;  // > 0: discrete space with values 0..n-1

  static Space Discrete(int64_t n);
  // Every element bounded by [low, high] (±infinity allowed).
  static Space Box(std::vector<int64_t> shape, DType dtype, double low, double high);
  // Per-element bounds; `low` and `high` have numel() entries each (or one, shared).
  static Space Box(std::vector<int64_t> shape, DType dtype, std::vector<double> low,
                   std::vector<double> high);

  bool is_discrete() const { return n > 0; }
  int64_t numel() const;
  size_t bytes() const { return static_cast<size_t>(numel()) * DTypeSize(dtype); }
  // Bounds of element i (discrete: 0 and n-1).
  double low_at(int64_t i) const;
  double high_at(int64_t i) const;
  // Smallest low and largest high over all elements.
  double min_low() const;
  double max_high() const;
  // True if `values` has numel() finite entries inside the bounds.
  bool Contains(std::span<const float> values) const;
  // Empty if `values` is a valid member of this box, else a message naming the first bad element.
  std::string Explain(std::span<const float> values) const;
  // {"type":"discrete","n"} or {"type":"box","shape","dtype","low","high"}: bounds as one number
  // when shared, else a list; infinite bounds as null.
  nlohmann::json ToJson() const;
  bool operator==(const Space& other) const = default;
};

}  // namespace neuromod::env

#endif  // NEUROMOD_ENV_SPACE_H_
