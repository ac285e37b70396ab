// Observation and action space descriptions (Gymnasium's Box and Discrete).
//
// A space is a shape, an element type and bounds; a discrete space has `n` > 0 values 0..n-1.
// Observations are written by environments into caller-owned contiguous buffers of
// `space.bytes()` bytes, in row-major order of `shape`.
#ifndef NEUROMOD_ENV_SPACE_H_
#define NEUROMOD_ENV_SPACE_H_

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace neuromod::env {

enum class DType : uint8_t { kUInt8, kFloat32 };

constexpr size_t DTypeSize(DType t) { return t == DType::kUInt8 ? 1 : 4; }
const char* DTypeName(DType t);

struct Space {
  std::vector<int64_t> shape;  // empty for a discrete space
  DType dtype = DType::kFloat32;
  double low = 0.0;
  double high = 0.0;
  int64_t n = 0;  // > 0: discrete space with values 0..n-1

  static Space Discrete(int64_t n);
  static Space Box(std::vector<int64_t> shape, DType dtype, double low, double high);

  bool is_discrete() const { return n > 0; }
  int64_t numel() const;
  size_t bytes() const { return static_cast<size_t>(numel()) * DTypeSize(dtype); }
  nlohmann::json ToJson() const;
};

}  // namespace neuromod::env

#endif  // NEUROMOD_ENV_SPACE_H_
