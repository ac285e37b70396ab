// The x86-64 baseline variant of nn/small_matmul.h's kernels: the same operations as the AVX2 +
// FMA one (small_matmul_avx2.cc), each fused multiply-add a std::fma per lane, so the bits agree.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "neuromod/nn/kernels.h"
#include "neuromod/nn/small_matmul_variants.h"

// The 32-byte vector helpers below are always inlined into their callers, so the ABI note GCC
// gives for passing them without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#define NEUROMOD_INLINE __attribute__((always_inline)) inline

namespace neuromod::nn::small_matmul::baseline {

using V8f = float __attribute__((vector_size(32)));

NEUROMOD_INLINE V8f Load(const float* p) {
  V8f v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
NEUROMOD_INLINE void Store(float* p, V8f v) { std::memcpy(p, &v, sizeof(v)); }
NEUROMOD_INLINE V8f Splat(float x) { return V8f{} + x; }
NEUROMOD_INLINE V8f Fma(V8f a, V8f b, V8f c) {
  V8f r;
  for (int k = 0; k < 8; ++k) r[k] = std::fma(a[k], b[k], c[k]);
  return r;
}

#include "neuromod/nn/small_matmul_kernels.inc"

}  // namespace neuromod::nn::small_matmul::baseline
