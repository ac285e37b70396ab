#include "env_helpers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

namespace neuromod::python {

std::vector<py::ssize_t> Shape(const env::Space& space) {
  return {space.shape.begin(), space.shape.end()};
}

std::string TypeName(py::handle value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

// A discrete action: a Python int, a numpy integer or a 0-d integer array, in 0..n-1.
int64_t ParseIndex(py::handle action, const env::Space& space, const std::string& env_name) {
  if (PyLong_CheckExact(action.ptr())) {  // the common case, without attribute lookups
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(action.ptr(), &overflow);
    if (overflow == 0 && v >= 0 && v < space.n) return v;
  }
  bool is_float = PyFloat_Check(action.ptr());
  if (!is_float && py::hasattr(action, "dtype")) {
    const py::object dtype = action.attr("dtype");
    if (py::hasattr(dtype, "kind")) {  // numpy scalars and arrays
      const std::string kind = py::str(dtype.attr("kind")).cast<std::string>();
      is_float = kind == "f" || kind == "c";
    } else if (py::hasattr(dtype, "is_floating_point")) {  // torch.dtype
      is_float = dtype.attr("is_floating_point").cast<bool>() ||
                 (py::hasattr(dtype, "is_complex") && dtype.attr("is_complex").cast<bool>());
    }
  }
  PyObject* index = is_float ? nullptr : PyNumber_Index(action.ptr());
  if (index == nullptr) {
    PyErr_Clear();
    throw py::type_error("environment '" + env_name +
                         "': a discrete action must be an integer in 0.." +
                         std::to_string(space.n - 1) + ", got " + TypeName(action) + " " +
                         py::repr(action).cast<std::string>());
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index, &overflow);
  Py_DECREF(index);
  if (overflow != 0 || v < 0 || v >= space.n) {
    throw py::value_error("environment '" + env_name + "': action " +
                          py::repr(action).cast<std::string>() +
                          " is out of range; valid actions are 0.." + std::to_string(space.n - 1));
  }
  return v;
}

// A Box action: anything numpy turns into numel() float32 values.
void ParseBox(py::handle action, const env::Space& space, const std::string& env_name,
              std::vector<float>& out) {
  py::array values;
  try {
    values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(action);
  } catch (const py::error_already_set&) {
    values = py::array();
  }
  if (!values || values.size() != space.numel()) {
    PyErr_Clear();
    throw py::value_error("environment '" + env_name + "': a continuous action must be " +
                          std::to_string(space.numel()) + " numbers (shape " +
                          py::repr(py::tuple(py::cast(Shape(space)))).cast<std::string>() +
                          "), got " + py::repr(action).cast<std::string>());
  }
  std::memcpy(out.data(), values.data(), out.size() * sizeof(float));
}

uint64_t ParseSeed(py::handle seed) {
  if (!PyLong_Check(seed.ptr()) && !py::hasattr(seed, "__index__")) {
    throw py::type_error("seed must be an integer in [0, 2**64 - 1], got " + TypeName(seed));
  }
  const py::int_ value(py::reinterpret_steal<py::object>(PyNumber_Index(seed.ptr())));
  if (value < py::int_(0) || value > py::int_(UINT64_MAX)) {
    throw py::value_error("seed " + py::repr(seed).cast<std::string>() +
                          " is outside [0, 2**64 - 1]");
  }
  return value.cast<uint64_t>();
}

void RejectOptions(py::handle options) {
  if (options.is_none()) return;
  if (!PyDict_Check(options.ptr())) throw py::type_error("reset options must be a dict or None");
  if (py::len(options) > 0) {
    throw py::value_error("reset options are not supported by neuromod environments (got " +
                          py::repr(options).cast<std::string>() +
                          "); configure the environment through make(...)");
  }
}

uint64_t EntropySeed() {
  std::random_device device;
  return (static_cast<uint64_t>(device()) << 32) ^ static_cast<uint64_t>(device());
}

py::array RenderPicture(const env::Environment& env, std::span<const std::byte> obs) {
  const env::Space& space = env.observation_space();
  int h = 0, w = 0;
  std::vector<uint8_t> rgb;
  if (space.dtype == env::DType::kUInt8 && space.shape.size() == 2) {
    h = static_cast<int>(space.shape[0]);
    w = static_cast<int>(space.shape[1]);
    rgb.resize(static_cast<size_t>(h * w * 3));
    for (size_t i = 0; i < obs.size(); ++i) {
      rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = static_cast<uint8_t>(obs[i]);
    }
  } else if (auto images = env.RenderImages(); !images.empty() && images[0].height > 1) {
    h = images[0].height;
    w = images[0].width;
    rgb = std::move(images[0].rgb);
  } else {
    const auto n = static_cast<size_t>(space.numel());
    std::vector<double> v(n);
    for (size_t i = 0; i < n; ++i) {
      if (space.dtype == env::DType::kUInt8) {
        v[i] = static_cast<double>(static_cast<uint8_t>(obs[i]));
      } else {
        float f = 0;
        std::memcpy(&f, obs.data() + i * sizeof(float), sizeof(float));
        v[i] = f;
      }
    }
    double lo = space.min_low(), hi = space.max_high();
    if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo) {
      lo = *std::min_element(v.begin(), v.end());
      hi = *std::max_element(v.begin(), v.end());
    }
    h = 1;
    w = static_cast<int>(n);
    rgb.resize(n * 3);
    for (size_t i = 0; i < n; ++i) {
      const double x = hi > lo ? (v[i] - lo) * 255.0 / (hi - lo) : 0.0;
      rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] =
          static_cast<uint8_t>(std::clamp(x, 0.0, 255.0));
    }
  }
  py::array_t<uint8_t> out({h, w, 3});
  std::memcpy(out.mutable_data(), rgb.data(), rgb.size());
  return out;
}

}  // namespace neuromod::python
