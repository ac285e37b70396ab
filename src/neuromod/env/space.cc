#include "neuromod/env/space.h"

namespace neuromod::env {

const char* DTypeName(DType t) { return t == DType::kUInt8 ? "uint8" : "float32"; }

Space Space::Discrete(int64_t n) {
  Space s;
  s.n = n;
  s.dtype = DType::kFloat32;
  s.low = 0;
  s.high = static_cast<double>(n - 1);
  return s;
}

Space Space::Box(std::vector<int64_t> shape, DType dtype, double low, double high) {
  Space s;
  s.shape = std::move(shape);
  s.dtype = dtype;
  s.low = low;
  s.high = high;
  return s;
}

int64_t Space::numel() const {
  if (is_discrete()) return 1;
  int64_t n_el = 1;
  for (auto d : shape) n_el *= d;
  return n_el;
}

nlohmann::json Space::ToJson() const {
  if (is_discrete()) return {{"type", "discrete"}, {"n", n}};
  return {
      {"type", "box"}, {"shape", shape}, {"dtype", DTypeName(dtype)}, {"low", low}, {"high", high}};
}

}  // namespace neuromod::env
