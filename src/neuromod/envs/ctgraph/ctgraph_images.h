// The CT-graph observation datasets, as the reference builds them (soltoggio/CT-graph `dev`,
// `gym_CTgraph/CTgraph_images.py`; spec /work/shared/reference/ctgraph_and_masks.md §1.4).
//
// 2D mode (`compute_random_set`): one `RandomState(seed)` draws, for each image in index order,
// a 4×4 grid of {0,1,2} (`randint(0,3,16)`), upscales it ×3 (Kronecker) to 12×12, multiplies by
// high_value/2 with high_value = 254 − noise_on_read, and rotates it by `randint(0,359)` degrees
// with skimage 0.19's `transform.rotate` (bilinear, centre (5.5, 5.5), inverse map, constant 0
// outside, clip to the input range, then `astype(uint8)`, i.e. truncation).
// 1D mode (`compute_highLevel_set`): image i is a vector of nr_of_images + 1 zeros with
// high_value at position i (the last slot is the reward cue).
//
// Platform note: the reference's rotation matrix comes from numpy's cos/sin and a BLAS product
// of 3×3 matrices. We use libm's cos/sin and a fused multiply-add where OpenBLAS's kernels fuse
// one. That matches skimage bit for bit on every image of seed 1 (all mask-lrl, PENN-A and
// meta-RL datasets); numpy builds whose sin/cos use AVX-512 SVML differ by 1-2 ulp at some
// angles, which changes a single pixel of the seed-2 (d2_imgseed2) dataset by one grey level.
#ifndef NEUROMOD_ENVS_CTGRAPH_CTGRAPH_IMAGES_H_
#define NEUROMOD_ENVS_CTGRAPH_CTGRAPH_IMAGES_H_

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace neuromod::envs::ctgraph {

inline constexpr int kImageSide = 12;
inline constexpr int kImagePixels = kImageSide * kImageSide;
// The reward cue covers rows and columns [kCueBegin, kCueEnd) of a 2D image.
inline constexpr int kCueBegin = 3;
inline constexpr int kCueEnd = 9;

// `skimage.transform.rotate(image, angle_degrees).astype(np.uint8)` for a 12×12 float image
// (row-major): output pixel (x, y) reads the input at
//   x_src = cos θ·(x − 5.5) − sin θ·(y − 5.5) + 5.5,  y_src = sin θ·(x − 5.5) + cos θ·(y − 5.5)
//   + 5.5
// bilinearly (out-of-image neighbours read 0), is clipped to the input's [min, max] (widened to
// include 0 when the output reaches 0 and the input does not, as skimage 0.19 does), and is
// truncated toward zero. Values must lie in [0, 255]. Allocation-free.
void RotateToUInt8(std::span<const double, kImagePixels> image, int angle_degrees,
                   std::span<uint8_t, kImagePixels> out);

// The 2D dataset: `count` images of kImagePixels bytes each, in index order.
std::vector<uint8_t> ComputeRandomSet(uint32_t seed, int count, int noise_on_read);

// The 1D dataset: `count` one-hot vectors of count + 1 bytes each, in index order.
std::vector<uint8_t> ComputeOneHotSet(int count, int noise_on_read);

// The dataset of (mode, seed, count, noise), computed once and shared, read-only, by every
// CT-graph instance that uses it (PENN-A and vectorised runs create environments by the
// thousand); released when its last user goes. Thread-safe.
std::shared_ptr<const std::vector<uint8_t>> SharedDataset(bool one_hot, uint32_t seed, int count,
                                                          int noise_on_read);

}  // namespace neuromod::envs::ctgraph

#endif  // NEUROMOD_ENVS_CTGRAPH_CTGRAPH_IMAGES_H_
