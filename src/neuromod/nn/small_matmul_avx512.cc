// The AVX-512 variant of nn/small_matmul.h's Forward (this file alone is compiled with -mavx512f
// -mavx512dq -mfma; small_matmul.cc calls it only when the CPU has them). A 512-bit register
// holds the eight-lane partial sums of two rows (r, r + 1) for one output, so every lane performs
// the same fused multiply-adds in the same order as the AVX2 and baseline kernels (eight lanes
// along `in`, then the fixed lane tree, the in % 8 tail, the bias): the same bits, half the
// instructions. The rows' x is first interleaved per chunk of eight, [x_r | x_{r+1}].
// GCC 12 reports its own _mm512_broadcast_f32x8 as reading an uninitialised value (a false
// positive in avx512dqintrin.h).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "neuromod/nn/small_matmul_variants.h"

#define NEUROMOD_INLINE __attribute__((always_inline)) inline

namespace neuromod::nn::small_matmul::avx512 {

namespace {

constexpr int64_t kLanes = 8;

// ((l0 + l4) + (l2 + l6)) + ((l1 + l5) + (l3 + l7)) of lanes [base, base + 8): Sum() of the
// eight-lane kernels.
NEUROMOD_INLINE float Sum(const float* l) {
  return ((l[0] + l[4]) + (l[2] + l[6])) + ((l[1] + l[5]) + (l[3] + l[7]));
}

// P row pairs × O outputs o .. o + O − 1: packed holds the pairs' interleaved x
// ([pair][chunk][16]).
template <int P, int O>
NEUROMOD_INLINE void ForwardPairs(const float* packed, int64_t chunks, const float* x, int64_t rows,
                                  int64_t in, const float* w, int64_t o, const float* bias,
                                  int64_t out, float* y) {
  __m512 acc[P][O];
  for (int p = 0; p < P; ++p) {
    for (int q = 0; q < O; ++q) acc[p][q] = _mm512_setzero_ps();
  }
  for (int64_t c = 0; c < chunks; ++c) {
    __m512 wv[O];
    for (int q = 0; q < O; ++q) {
      wv[q] = _mm512_broadcast_f32x8(_mm256_loadu_ps(w + (o + q) * in + c * kLanes));
    }
    for (int p = 0; p < P; ++p) {
      const __m512 xv = _mm512_loadu_ps(packed + (p * chunks + c) * 2 * kLanes);
      for (int q = 0; q < O; ++q) acc[p][q] = _mm512_fmadd_ps(xv, wv[q], acc[p][q]);
    }
  }
  const int64_t main = chunks * kLanes;
  alignas(64) float lanes[16];
  for (int p = 0; p < P; ++p) {
    for (int q = 0; q < O; ++q) {
      _mm512_store_ps(lanes, acc[p][q]);
      for (int half = 0; half < 2; ++half) {
        const int64_t r = 2 * p + half;
        if (r >= rows) continue;
        float s = Sum(lanes + half * kLanes);
        for (int64_t i = main; i < in; ++i) s = std::fma(x[r * in + i], w[(o + q) * in + i], s);
        if (bias != nullptr) s += bias[o + q];
        y[r * out + o + q] = s;
      }
    }
  }
}

// Four outputs per pass over the chunks (eight accumulators for two pairs).
template <int P>
NEUROMOD_INLINE void ForwardBlock(const float* packed, int64_t chunks, const float* x, int64_t rows,
                                  int64_t in, const float* w, int64_t out, const float* bias,
                                  float* y, int64_t o_begin, int64_t o_end) {
  constexpr int kO = 4;
  int64_t o = o_begin;
  for (; o + kO <= o_end; o += kO) {
    ForwardPairs<P, kO>(packed, chunks, x, rows, in, w, o, bias, out, y);
  }
  for (; o < o_end; ++o) ForwardPairs<P, 1>(packed, chunks, x, rows, in, w, o, bias, out, y);
}

}  // namespace

void ForwardColumns(const float* x, int64_t m, int64_t in, const float* w, int64_t out,
                    const float* bias, float* y, int64_t o_begin, int64_t o_end) {
  const int64_t chunks = in / kLanes;
  // Up to 4 rows (2 pairs) at a time (measured: faster than 8 rows with fewer outputs per pass);
  // the pairs' x interleaved per chunk (an odd last row is paired with zeros, whose results are
  // dropped). Grown once per thread, then reused.
  thread_local std::vector<float> packed;
  const size_t need = static_cast<size_t>(2 * chunks * 2 * kLanes);
  if (packed.size() < need) packed.resize(need);
  for (int64_t r0 = 0; r0 < m; r0 += 4) {
    const int64_t rows = m - r0 < 4 ? m - r0 : 4;
    const int pairs = static_cast<int>((rows + 1) / 2);
    const float* xb = x + r0 * in;
    for (int p = 0; p < pairs; ++p) {
      for (int64_t c = 0; c < chunks; ++c) {
        float* dst = packed.data() + (p * chunks + c) * 2 * kLanes;
        for (int half = 0; half < 2; ++half) {
          const int64_t r = 2 * p + half;
          for (int64_t k = 0; k < kLanes; ++k) {
            dst[half * kLanes + k] = r < rows ? xb[r * in + c * kLanes + k] : 0.0f;
          }
        }
      }
    }
    float* yb = y + r0 * out;
    if (pairs == 2) {
      ForwardBlock<2>(packed.data(), chunks, xb, rows, in, w, out, bias, yb, o_begin, o_end);
    } else {
      ForwardBlock<1>(packed.data(), chunks, xb, rows, in, w, out, bias, yb, o_begin, o_end);
    }
  }
}

void Forward(const float* x, int64_t m, int64_t in, const float* w, int64_t out, const float* bias,
             float* y) {
  ForwardColumns(x, m, in, w, out, bias, y, 0, out);
}

}  // namespace neuromod::nn::small_matmul::avx512
