// The AVX2 + FMA variant of nn/small_matmul.h's kernels (this file alone is compiled with -mavx2
// -mfma; small_matmul.cc calls it only when the CPU has both).
#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "neuromod/nn/kernels.h"
#include "neuromod/nn/small_matmul_variants.h"

#define NEUROMOD_INLINE __attribute__((always_inline)) inline

namespace neuromod::nn::small_matmul::avx2 {

using V8f = float __attribute__((vector_size(32)));

NEUROMOD_INLINE V8f Load(const float* p) {
  V8f v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
NEUROMOD_INLINE void Store(float* p, V8f v) { std::memcpy(p, &v, sizeof(v)); }
NEUROMOD_INLINE V8f Splat(float x) { return V8f{} + x; }
NEUROMOD_INLINE V8f Fma(V8f a, V8f b, V8f c) {
  return reinterpret_cast<V8f>(_mm256_fmadd_ps(
      reinterpret_cast<__m256>(a), reinterpret_cast<__m256>(b), reinterpret_cast<__m256>(c)));
}

#include "neuromod/nn/small_matmul_kernels.inc"

}  // namespace neuromod::nn::small_matmul::avx2
