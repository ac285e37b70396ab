#include "neuromod/env/space.h"

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::env {
namespace {

nlohmann::json BoundJson(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json BoundsJson(const std::vector<double>& bounds) {
  if (bounds.size() == 1) return BoundJson(bounds[0]);
  nlohmann::json out = nlohmann::json::array();
  for (double v : bounds) out.push_back(BoundJson(v));
  return out;
}

}  // namespace

const char* DTypeName(DType t) { return t == DType::kUInt8 ? "uint8" : "float32"; }

Space Space::Discrete(int64_t n) {
  Space s;
  s.n = n;
  s.dtype = DType::kFloat32;
  return s;
}

Space Space::Box(std::vector<int64_t> shape, DType dtype, double low, double high) {
  return Box(std::move(shape), dtype, std::vector<double>{low}, std::vector<double>{high});
}

Space Space::Box(std::vector<int64_t> shape, DType dtype, std::vector<double> low,
                 std::vector<double> high) {
  Space s;
  s.shape = std::move(shape);
  s.dtype = dtype;
  const auto count = static_cast<size_t>(s.numel());
  NEUROMOD_CHECK((low.size() == 1 || low.size() == count) && low.size() == high.size(),
                 "Space::Box: ", low.size(), " low and ", high.size(), " high bounds for ", count,
                 " elements");
  for (size_t i = 0; i < low.size(); ++i) {
    NEUROMOD_CHECK(!std::isnan(low[i]) && !std::isnan(high[i]) && low[i] <= high[i],
                   "Space::Box: element ", i, " has bounds [", low[i], ", ", high[i], "]");
  }
  s.low = std::move(low);
  s.high = std::move(high);
  return s;
}

int64_t Space::numel() const {
  if (is_discrete()) return 1;
  int64_t n_el = 1;
  for (auto d : shape) n_el *= d;
  return n_el;
}

double Space::low_at(int64_t i) const {
  if (is_discrete()) return 0.0;
  return low.size() == 1 ? low[0] : low[static_cast<size_t>(i)];
}

double Space::high_at(int64_t i) const {
  if (is_discrete()) return static_cast<double>(n - 1);
  return high.size() == 1 ? high[0] : high[static_cast<size_t>(i)];
}

double Space::min_low() const {
  if (is_discrete()) return 0.0;
  return *std::min_element(low.begin(), low.end());
}

double Space::max_high() const {
  if (is_discrete()) return static_cast<double>(n - 1);
  return *std::max_element(high.begin(), high.end());
}

std::string Space::Explain(std::span<const float> values) const {
  if (is_discrete()) return "a discrete space takes an action index, not a vector";
  if (static_cast<int64_t>(values.size()) != numel()) {
    return internal::Concat(values.size(), " values given; expected ", numel());
  }
  for (size_t i = 0; i < values.size(); ++i) {
    const float v = values[i];
    const auto e = static_cast<int64_t>(i);
    if (!std::isfinite(v)) return internal::Concat("element ", i, " (", v, ") is not finite");
    // Bounds are compared in the action's precision (float32), as Gymnasium's Box stores them.
    if (v < static_cast<float>(low_at(e)) || v > static_cast<float>(high_at(e))) {
      return internal::Concat("element ", i, " (", v, ") is outside [", low_at(e), ", ", high_at(e),
                              "]");
    }
  }
  return "";
}

bool Space::Contains(std::span<const float> values) const { return Explain(values).empty(); }

nlohmann::json Space::ToJson() const {
  if (is_discrete()) return {{"type", "discrete"}, {"n", n}};
  return {{"type", "box"},
          {"shape", shape},
          {"dtype", DTypeName(dtype)},
          {"low", BoundsJson(low)},
          {"high", BoundsJson(high)}};
}

}  // namespace neuromod::env
