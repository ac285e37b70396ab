#include "neuromod/envs/ctgraph/ctgraph_images.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <tuple>

#include "neuromod/core/error.h"
#include "neuromod/core/random/numpy_random_state.h"

namespace neuromod::envs::ctgraph {

namespace {
constexpr double kCentre = (kImageSide - 1) / 2.0;  // skimage: (cols, rows) / 2 - 0.5

// skimage's get_pixel2d in 'constant' mode with cval 0.
double Pixel(std::span<const double, kImagePixels> image, long row, long col) {
  if (row < 0 || row >= kImageSide || col < 0 || col >= kImageSide) return 0.0;
  return image[static_cast<size_t>(row * kImageSide + col)];
}
}  // namespace

void RotateToUInt8(std::span<const double, kImagePixels> image, int angle_degrees,
                   std::span<uint8_t, kImagePixels> out) {
  // np.deg2rad(angle) = angle * (pi / 180).
  const double theta = static_cast<double>(angle_degrees) * (std::numbers::pi / 180.0);
  const double cos_t = std::cos(theta);
  const double sin_t = std::sin(theta);
  // The affine inverse map T(c) · R(θ) · T(−c). The translation entries are dot products of
  // a matrix row with (−c, −c, 1); OpenBLAS's dgemm evaluates them as fma(b, −c, a·(−c)).
  const double h0 = cos_t;
  const double h1 = -sin_t;
  const double h2 = std::fma(-sin_t, -kCentre, cos_t * -kCentre) + kCentre;
  const double h3 = sin_t;
  const double h4 = cos_t;
  const double h5 = std::fma(cos_t, -kCentre, sin_t * -kCentre) + kCentre;

  std::array<double, kImagePixels> warped;
  for (int y = 0; y < kImageSide; ++y) {
    for (int x = 0; x < kImageSide; ++x) {
      const double xd = x;
      const double yd = y;
      // Same evaluation order as skimage's _transform_affine. (ISO C++ mode compiles with
      // -ffp-contract=off, so none of these products is fused.)
      const double c = h0 * xd + h1 * yd + h2;
      const double r = h3 * xd + h4 * yd + h5;
      const long min_r = static_cast<long>(std::floor(r));
      const long min_c = static_cast<long>(std::floor(c));
      const long max_r = static_cast<long>(std::ceil(r));
      const long max_c = static_cast<long>(std::ceil(c));
      const double dr = r - static_cast<double>(min_r);
      const double dc = c - static_cast<double>(min_c);
      const double top_left = Pixel(image, min_r, min_c);
      const double top_right = Pixel(image, min_r, max_c);
      const double bottom_left = Pixel(image, max_r, min_c);
      const double bottom_right = Pixel(image, max_r, max_c);
      const double top = (1 - dc) * top_left + dc * top_right;
      const double bottom = (1 - dc) * bottom_left + dc * bottom_right;
      warped[static_cast<size_t>(y * kImageSide + x)] = (1 - dr) * top + dr * bottom;
    }
  }

  // skimage 0.19 `_clip_warp_output` with mode 'constant', cval 0.
  const auto [in_min_it, in_max_it] = std::minmax_element(image.begin(), image.end());
  double lo = *in_min_it;
  double hi = *in_max_it;
  const auto [out_min_it, out_max_it] = std::minmax_element(warped.begin(), warped.end());
  const bool cval_outside_input = !(lo <= 0.0 && 0.0 <= hi);
  const bool cval_in_output = *out_min_it <= 0.0 && 0.0 <= *out_max_it;
  if (cval_outside_input && cval_in_output) {
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
  }
  for (size_t i = 0; i < warped.size(); ++i) {
    const double v = std::clamp(warped[i], lo, hi);
    NEUROMOD_CHECK(v >= 0.0 && v < 256.0, "rotated pixel value ", v, " is outside [0, 256)");
    out[i] = static_cast<uint8_t>(v);  // astype(uint8): truncation toward zero
  }
}

std::vector<uint8_t> ComputeRandomSet(uint32_t seed, int count, int noise_on_read) {
  NEUROMOD_CHECK(count >= 0 && noise_on_read >= 0 && noise_on_read <= 254);
  NumpyRandomState rnd(seed);
  const double high_value = 254 - noise_on_read;
  std::vector<uint8_t> dataset(static_cast<size_t>(count) * kImagePixels);
  std::array<int64_t, 16> cells;
  std::array<double, kImagePixels> upscaled;
  for (int i = 0; i < count; ++i) {
    rnd.RandInt(0, 3, cells);
    for (int y = 0; y < kImageSide; ++y) {
      for (int x = 0; x < kImageSide; ++x) {
        const auto cell = static_cast<double>(cells[static_cast<size_t>((y / 3) * 4 + x / 3)]);
        // np.kron(small, ones((3, 3))) * high_value / 2, evaluated left to right.
        upscaled[static_cast<size_t>(y * kImageSide + x)] = cell * high_value / 2;
      }
    }
    const auto angle = static_cast<int>(rnd.RandInt(0, 359));
    RotateToUInt8(
        upscaled, angle,
        std::span<uint8_t, kImagePixels>(dataset.data() + i * kImagePixels, kImagePixels));
  }
  return dataset;
}

std::vector<uint8_t> ComputeOneHotSet(int count, int noise_on_read) {
  NEUROMOD_CHECK(count >= 0 && noise_on_read >= 0 && noise_on_read <= 254);
  const size_t size = static_cast<size_t>(count) + 1;
  std::vector<uint8_t> dataset(static_cast<size_t>(count) * size, 0);
  for (int i = 0; i < count; ++i) {
    dataset[static_cast<size_t>(i) * size + static_cast<size_t>(i)] =
        static_cast<uint8_t>(254 - noise_on_read);
  }
  return dataset;
}

std::shared_ptr<const std::vector<uint8_t>> SharedDataset(bool one_hot, uint32_t seed, int count,
                                                          int noise_on_read) {
  using Key = std::tuple<bool, uint32_t, int, int>;
  static std::mutex mutex;
  static std::map<Key, std::weak_ptr<const std::vector<uint8_t>>> cache;
  const Key key{one_hot, one_hot ? 0u : seed, count, noise_on_read};
  std::lock_guard<std::mutex> lock(mutex);
  if (auto existing = cache[key].lock()) return existing;
  auto fresh = std::make_shared<const std::vector<uint8_t>>(
      one_hot ? ComputeOneHotSet(count, noise_on_read)
              : ComputeRandomSet(seed, count, noise_on_read));
  cache[key] = fresh;
  return fresh;
}

}  // namespace neuromod::envs::ctgraph
