// The kernels of nn/small_matmul.h, included by small_matmul_avx2.cc (AVX2 + FMA) and
// small_matmul_baseline.cc (x86-64 baseline) inside a namespace of their own, after each defined
//   V8f (eight floats), Load, Store, Splat, Fma(a, b, c) = a·b + c rounded once, per lane.
// Both variants perform the same IEEE operations in the same order (the baseline's fused
// multiply-adds are std::fma), so they give the same bits. No includes here.

constexpr int64_t kLanes = 8;

// ((l0 + l4) + (l2 + l6)) + ((l1 + l5) + (l3 + l7)): a fixed order.
NEUROMOD_INLINE float Sum(V8f v) {
  return ((v[0] + v[4]) + (v[2] + v[6])) + ((v[1] + v[5]) + (v[3] + v[7]));
}

// y[r, o..o+O) for R rows: R·O accumulators of eight lanes along `in`, the in % 8 tail added
// after the lanes are summed.
template <int R, int O>
NEUROMOD_INLINE void ForwardBlock(const float* x, int64_t in, const float* w, int64_t o,
                                  const float* bias, int64_t out, float* y) {
  V8f acc[R][O];
  for (int r = 0; r < R; ++r) {
    for (int q = 0; q < O; ++q) acc[r][q] = V8f{};
  }
  const int64_t main = in / kLanes * kLanes;
  for (int64_t i = 0; i < main; i += kLanes) {
    V8f wv[O];
    for (int q = 0; q < O; ++q) wv[q] = Load(w + (o + q) * in + i);
    for (int r = 0; r < R; ++r) {
      const V8f xv = Load(x + r * in + i);
      for (int q = 0; q < O; ++q) acc[r][q] = Fma(xv, wv[q], acc[r][q]);
    }
  }
  for (int r = 0; r < R; ++r) {
    for (int q = 0; q < O; ++q) {
      float s = Sum(acc[r][q]);
      for (int64_t i = main; i < in; ++i) s = std::fma(x[r * in + i], w[(o + q) * in + i], s);
      if (bias != nullptr) s += bias[o + q];
      y[r * out + o + q] = s;
    }
  }
}

// Up to four rows, two outputs per pass over `in` (six loads per eight multiply-adds).
template <int R>
NEUROMOD_INLINE void ForwardRows(const float* x, int64_t in, const float* w, int64_t out,
                                 const float* bias, float* y, int64_t o_begin, int64_t o_end) {
  int64_t o = o_begin;
  for (; o + 2 <= o_end; o += 2) ForwardBlock<R, 2>(x, in, w, o, bias, out, y);
  for (; o < o_end; ++o) ForwardBlock<R, 1>(x, in, w, o, bias, out, y);
}

// dx[r, i..i+8·C) over R rows: Σ_o dy[r, o]·W[o, i..) in order of o, C chunks at a time.
template <int R, int C>
NEUROMOD_INLINE void InputGradientChunks(const float* dy, int64_t out, const float* w, int64_t in,
                                         int64_t i, bool accumulate, float* dx) {
  V8f acc[R][C];
  for (int r = 0; r < R; ++r) {
    for (int k = 0; k < C; ++k) acc[r][k] = V8f{};
  }
  for (int64_t o = 0; o < out; ++o) {
    V8f wv[C];
    for (int k = 0; k < C; ++k) wv[k] = Load(w + o * in + i + k * kLanes);
    for (int r = 0; r < R; ++r) {
      const V8f b = Splat(dy[r * out + o]);
      for (int k = 0; k < C; ++k) acc[r][k] = Fma(b, wv[k], acc[r][k]);
    }
  }
  for (int r = 0; r < R; ++r) {
    for (int k = 0; k < C; ++k) {
      float* p = dx + r * in + i + k * kLanes;
      Store(p, accumulate ? Load(p) + acc[r][k] : acc[r][k]);
    }
  }
}

// Columns [i_begin, i_end) of dx; i_begin is a multiple of 8 (or ≥ the last multiple of 8).
template <int R>
NEUROMOD_INLINE void InputGradientRows(const float* dy, int64_t out, const float* w, int64_t in,
                                       bool accumulate, float* dx, int64_t i_begin, int64_t i_end) {
  const int64_t whole = in / kLanes * kLanes;
  const int64_t main = whole < i_end ? whole : i_end;
  int64_t i = i_begin;
  for (; i + 2 * kLanes <= main; i += 2 * kLanes) {
    InputGradientChunks<R, 2>(dy, out, w, in, i, accumulate, dx);
  }
  for (; i + kLanes <= main; i += kLanes)
    InputGradientChunks<R, 1>(dy, out, w, in, i, accumulate, dx);
  for (i = whole > i_begin ? whole : i_begin; i < i_end; ++i) {
    for (int r = 0; r < R; ++r) {
      float s = 0.0f;
      for (int64_t o = 0; o < out; ++o) s = std::fma(dy[r * out + o], w[o * in + i], s);
      dx[r * in + i] = accumulate ? dx[r * in + i] + s : s;
    }
  }
}

template <int R>
struct ForwardKernel {
  NEUROMOD_INLINE static void Run(const float* x, float* y, int64_t in, const float* w, int64_t out,
                                  const float* bias, int64_t o_begin, int64_t o_end) {
    ForwardRows<R>(x, in, w, out, bias, y, o_begin, o_end);
  }
};

template <int R>
struct InputGradientKernel {
  NEUROMOD_INLINE static void Run(const float* dy, float* dx, int64_t out, const float* w,
                                  int64_t in, bool accumulate, int64_t i_begin, int64_t i_end) {
    InputGradientRows<R>(dy, out, w, in, accumulate, dx, i_begin, i_end);
  }
};

// Rows of a batch in blocks of at most 4, each block through Kernel<R>.
template <template <int> class Kernel, class... Args>
NEUROMOD_INLINE void ForRowBlocks(int64_t m, int64_t x_stride, int64_t y_stride, const float* x,
                                  float* y, Args... args) {
  for (int64_t r0 = 0; r0 < m; r0 += 4) {
    const float* xb = x + r0 * x_stride;
    float* yb = y + r0 * y_stride;
    switch (m - r0 >= 4 ? 4 : m - r0) {
      case 4:
        Kernel<4>::Run(xb, yb, args...);
        break;
      case 3:
        Kernel<3>::Run(xb, yb, args...);
        break;
      case 2:
        Kernel<2>::Run(xb, yb, args...);
        break;
      default:
        Kernel<1>::Run(xb, yb, args...);
        break;
    }
  }
}

// G[o, i..i+8) = Σ_r dy[r, o]·x[r, i..i+8): for R = 1..8 rows a pairwise tree (short dependency
// chains), for R = 0 (m > 8 rows, known at run time) in order of r. The in % 8 tail one by one,
// in order of r.
template <int R>
NEUROMOD_INLINE V8f GradientLanes(const float* dy, const float* x, int64_t m, int64_t out,
                                  int64_t in, int64_t o, int64_t i) {
  if constexpr (R == 0) {
    V8f g = Splat(dy[o]) * Load(x + i);
    for (int64_t r = 1; r < m; ++r) g = Fma(Splat(dy[r * out + o]), Load(x + r * in + i), g);
    return g;
  } else {
    // pair[p] = dy[2p]·x[2p] + dy[2p+1]·x[2p+1] (one multiply, one fused multiply-add).
    V8f pair[(R + 1) / 2];
    for (int p = 0; p < (R + 1) / 2; ++p) {
      const int r = 2 * p;
      pair[p] = Splat(dy[r * out + o]) * Load(x + r * in + i);
      if (r + 1 < R)
        pair[p] = Fma(Splat(dy[(r + 1) * out + o]), Load(x + (r + 1) * in + i), pair[p]);
    }
    if constexpr (R <= 2) {
      return pair[0];
    } else if constexpr (R <= 4) {
      return pair[0] + pair[1];
    } else if constexpr (R <= 6) {
      return (pair[0] + pair[1]) + pair[2];
    } else {
      return (pair[0] + pair[1]) + (pair[2] + pair[3]);
    }
  }
}
NEUROMOD_INLINE float GradientScalar(const float* dy, const float* x, int64_t m, int64_t out,
                                     int64_t in, int64_t o, int64_t i) {
  float g = dy[o] * x[i];
  for (int64_t r = 1; r < m; ++r) g = std::fma(dy[r * out + o], x[r * in + i], g);
  return g;
}

template <int R>
NEUROMOD_INLINE void WeightGradientImpl(const float* dy, const float* x, int64_t m, int64_t out,
                                        int64_t in, bool accumulate, float* dw, int64_t o_begin,
                                        int64_t o_end) {
  const int64_t main = in / kLanes * kLanes;
  for (int64_t o = o_begin; o < o_end; ++o) {
    float* row = dw + o * in;
    for (int64_t i = 0; i < main; i += kLanes) {
      const V8f g = GradientLanes<R>(dy, x, m, out, in, o, i);
      Store(row + i, accumulate ? Load(row + i) + g : g);
    }
    for (int64_t i = main; i < in; ++i) {
      const float g = GradientScalar(dy, x, m, out, in, o, i);
      row[i] = accumulate ? row[i] + g : g;
    }
  }
}

// g(s): 1[s ≥ 0], 1[s > 0] or max(s, 0).
NEUROMOD_INLINE V8f Gate(V8f s, kernels::MaskFunction f) {
  const V8f zero{};
  const V8f one = Splat(1.0f);
  switch (f) {
    case kernels::MaskFunction::kBinary:
      return s >= zero ? one : zero;
    case kernels::MaskFunction::kBinaryStrict:
      return s > zero ? one : zero;
    default:
      return s > zero ? s : zero;
  }
}
NEUROMOD_INLINE float GateScalar(float s, kernels::MaskFunction f) {
  switch (f) {
    case kernels::MaskFunction::kBinary:
      return s >= 0.0f ? 1.0f : 0.0f;
    case kernels::MaskFunction::kBinaryStrict:
      return s > 0.0f ? 1.0f : 0.0f;
    default:
      return s > 0.0f ? s : 0.0f;
  }
}

// <d_row, src[0, in)> added to the eight lanes at `acc` (two register chains over alternate
// chunks; the in % 8 tail into lane 0), a fixed order.
NEUROMOD_INLINE void AddRowDot(const float* d_row, const float* src, int64_t in, float* acc) {
  const int64_t main = in / kLanes * kLanes;
  V8f a0{}, a1{};
  int64_t i = 0;
  for (; i + 2 * kLanes <= main; i += 2 * kLanes) {
    a0 = Fma(Load(d_row + i), Load(src + i), a0);
    a1 = Fma(Load(d_row + i + kLanes), Load(src + i + kLanes), a1);
  }
  if (i < main) a0 = Fma(Load(d_row + i), Load(src + i), a0);
  V8f sum = Load(acc) + (a0 + a1);
  for (i = main; i < in; ++i) sum[0] = std::fma(d_row[i], src[i], sum[0]);
  Store(acc, sum);
}

template <int R>
NEUROMOD_INLINE void MaskedWeightGradientImpl(const float* dy, const float* x, int64_t m,
                                              int64_t out, int64_t in, const float* w, float c_t,
                                              float* own_grad, const float* own,
                                              const float* previous, int t, float* lanes,
                                              float* d_row) {
  const int64_t n = out * in;
  const int64_t main = in / kLanes * kLanes;
  const V8f cv = Splat(c_t);
  const bool scaled = c_t != 1.0f;
  for (int64_t o = 0; o < out; ++o) {
    const int64_t base = o * in;
    for (int64_t i = 0; i < main; i += kLanes) {
      const int64_t e = base + i;
      const V8f d = GradientLanes<R>(dy, x, m, out, in, o, i) * Load(w + e);
      Store(own_grad + e, scaled ? Fma(cv, d, Load(own_grad + e)) : Load(own_grad + e) + d);
      if (lanes != nullptr) Store(d_row + i, d);
    }
    for (int64_t i = main; i < in; ++i) {
      const int64_t e = base + i;
      const float d = GradientScalar(dy, x, m, out, in, o, i) * w[e];
      own_grad[e] = scaled ? std::fma(c_t, d, own_grad[e]) : own_grad[e] + d;
      if (lanes != nullptr) d_row[i] = d;
    }
    if (lanes == nullptr) continue;
    // The row of d (in L1) against the row of every previous score tensor and of own.
    for (int j = 0; j < t; ++j) AddRowDot(d_row, previous + j * n + base, in, lanes + j * kLanes);
    AddRowDot(d_row, own + base, in, lanes + t * kLanes);
  }
}

// The row dot of AddRowDot before it is added to the running lanes: (a0 + a1), stored at `out`.
NEUROMOD_INLINE void RowDot(const float* d_row, const float* src, int64_t in, float* out) {
  const int64_t main = in / kLanes * kLanes;
  V8f a0{}, a1{};
  int64_t i = 0;
  for (; i + 2 * kLanes <= main; i += 2 * kLanes) {
    a0 = Fma(Load(d_row + i), Load(src + i), a0);
    a1 = Fma(Load(d_row + i + kLanes), Load(src + i + kLanes), a1);
  }
  if (i < main) a0 = Fma(Load(d_row + i), Load(src + i), a0);
  Store(out, a0 + a1);
}

// Rows [o_begin, o_end) of MaskedWeightGradientImpl, with each row's dots stored instead of added
// to running lanes: row_sums[(o·(t + 1) + j)·8 ..] and the row's in % 8 tail of d at
// row_tails[o·(in % 8) ..], for ReduceMaskedDots to add in order of o.
template <int R>
NEUROMOD_INLINE void MaskedWeightGradientRowsImpl(const float* dy, const float* x, int64_t m,
                                                  int64_t out, int64_t in, const float* w,
                                                  float c_t, float* own_grad, const float* own,
                                                  const float* previous, int t, int64_t o_begin,
                                                  int64_t o_end, float* row_sums, float* row_tails,
                                                  float* d_row) {
  const int64_t n = out * in;
  const int64_t main = in / kLanes * kLanes;
  const int64_t tail = in - main;
  const V8f cv = Splat(c_t);
  const bool scaled = c_t != 1.0f;
  for (int64_t o = o_begin; o < o_end; ++o) {
    const int64_t base = o * in;
    for (int64_t i = 0; i < main; i += kLanes) {
      const int64_t e = base + i;
      const V8f d = GradientLanes<R>(dy, x, m, out, in, o, i) * Load(w + e);
      Store(own_grad + e, scaled ? Fma(cv, d, Load(own_grad + e)) : Load(own_grad + e) + d);
      if (row_sums != nullptr) Store(d_row + i, d);
    }
    for (int64_t i = main; i < in; ++i) {
      const int64_t e = base + i;
      const float d = GradientScalar(dy, x, m, out, in, o, i) * w[e];
      own_grad[e] = scaled ? std::fma(c_t, d, own_grad[e]) : own_grad[e] + d;
      if (row_sums == nullptr) continue;
      d_row[i] = d;
      row_tails[o * tail + (i - main)] = d;
    }
    if (row_sums == nullptr) continue;
    float* sums = row_sums + o * (t + 1) * kLanes;
    for (int j = 0; j < t; ++j) RowDot(d_row, previous + j * n + base, in, sums + j * kLanes);
    RowDot(d_row, own + base, in, sums + t * kLanes);
  }
}

template <int R>
struct MaskedWeightGradientRowsKernel {
  NEUROMOD_INLINE static void Run(const float* dy, const float* x, int64_t m, int64_t out,
                                  int64_t in, const float* w, float c_t, float* own_grad,
                                  const float* own, const float* previous, int t, int64_t o_begin,
                                  int64_t o_end, float* row_sums, float* row_tails, float* d_row) {
    MaskedWeightGradientRowsImpl<R>(dy, x, m, out, in, w, c_t, own_grad, own, previous, t, o_begin,
                                    o_end, row_sums, row_tails, d_row);
  }
};

// Calls F<R>::Run(args...) with R = m for 1 <= m <= 8, R = 0 (run-time row count) otherwise.
template <template <int> class F, class... Args>
NEUROMOD_INLINE void ByRows(int64_t m, Args... args) {
  switch (m) {
    case 1:
      F<1>::Run(args...);
      break;
    case 2:
      F<2>::Run(args...);
      break;
    case 3:
      F<3>::Run(args...);
      break;
    case 4:
      F<4>::Run(args...);
      break;
    case 5:
      F<5>::Run(args...);
      break;
    case 6:
      F<6>::Run(args...);
      break;
    case 7:
      F<7>::Run(args...);
      break;
    case 8:
      F<8>::Run(args...);
      break;
    default:
      F<0>::Run(args...);
      break;
  }
}

template <int R>
struct WeightGradientKernel {
  NEUROMOD_INLINE static void Run(const float* dy, const float* x, int64_t m, int64_t out,
                                  int64_t in, bool accumulate, float* dw, int64_t o_begin,
                                  int64_t o_end) {
    WeightGradientImpl<R>(dy, x, m, out, in, accumulate, dw, o_begin, o_end);
  }
};

template <int R>
struct MaskedWeightGradientKernel {
  NEUROMOD_INLINE static void Run(const float* dy, const float* x, int64_t m, int64_t out,
                                  int64_t in, const float* w, float c_t, float* own_grad,
                                  const float* own, const float* previous, int t, float* lanes,
                                  float* d_row) {
    MaskedWeightGradientImpl<R>(dy, x, m, out, in, w, c_t, own_grad, own, previous, t, lanes,
                                d_row);
  }
};

void Forward(const float* x, int64_t m, int64_t in, const float* w, int64_t out, const float* bias,
             float* y) {
  ForRowBlocks<ForwardKernel>(m, in, out, x, y, in, w, out, bias, int64_t{0}, out);
}
void ForwardColumns(const float* x, int64_t m, int64_t in, const float* w, int64_t out,
                    const float* bias, float* y, int64_t o_begin, int64_t o_end) {
  ForRowBlocks<ForwardKernel>(m, in, out, x, y, in, w, out, bias, o_begin, o_end);
}

void InputGradient(const float* dy, int64_t m, int64_t out, const float* w, int64_t in,
                   bool accumulate, float* dx) {
  ForRowBlocks<InputGradientKernel>(m, out, in, dy, dx, out, w, in, accumulate, int64_t{0}, in);
}
void InputGradientColumns(const float* dy, int64_t m, int64_t out, const float* w, int64_t in,
                          bool accumulate, float* dx, int64_t i_begin, int64_t i_end) {
  ForRowBlocks<InputGradientKernel>(m, out, in, dy, dx, out, w, in, accumulate, i_begin, i_end);
}

void WeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                    bool accumulate, float* dw) {
  ByRows<WeightGradientKernel>(m, dy, x, m, out, in, accumulate, dw, int64_t{0}, out);
}
void WeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                        bool accumulate, float* dw, int64_t o_begin, int64_t o_end) {
  ByRows<WeightGradientKernel>(m, dy, x, m, out, in, accumulate, dw, o_begin, o_end);
}

void CombinedMaskedWeight(float c_t, const float* own, const float* previous, const float* c, int t,
                          const float* w, int64_t n, kernels::MaskFunction f, float* w_eff) {
  CombinedMaskedWeightPart(c_t, own, previous, c, t, w, n, f, w_eff, 0, n);
}

void CombinedMaskedWeightPart(float c_t, const float* own, const float* previous, const float* c,
                              int t, const float* w, int64_t n, kernels::MaskFunction f,
                              float* w_eff, int64_t e_begin, int64_t e_end) {
  constexpr int64_t kChunks = 4;  // independent sums in flight per pass over the t tensors
  int64_t e = e_begin;
  for (; e + kChunks * kLanes <= e_end; e += kChunks * kLanes) {
    V8f s[kChunks];
    for (int64_t k = 0; k < kChunks; ++k) s[k] = Splat(c_t) * Load(own + e + k * kLanes);
    for (int j = 0; j < t; ++j) {
      const V8f cj = Splat(c[j]);
      const float* p = previous + j * n + e;
      for (int64_t k = 0; k < kChunks; ++k) s[k] = Fma(cj, Load(p + k * kLanes), s[k]);
    }
    for (int64_t k = 0; k < kChunks; ++k) {
      Store(w_eff + e + k * kLanes, Load(w + e + k * kLanes) * Gate(s[k], f));
    }
  }
  for (; e + kLanes <= e_end; e += kLanes) {
    V8f s = Splat(c_t) * Load(own + e);
    for (int j = 0; j < t; ++j) s = Fma(Splat(c[j]), Load(previous + j * n + e), s);
    Store(w_eff + e, Load(w + e) * Gate(s, f));
  }
  for (; e < e_end; ++e) {
    float s = c_t * own[e];
    for (int j = 0; j < t; ++j) s = std::fma(c[j], previous[j * n + e], s);
    w_eff[e] = w[e] * GateScalar(s, f);
  }
}

void MaskedWeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                          const float* w, float c_t, float* own_grad, const float* own,
                          const float* previous, int t, double* dots, float* lanes) {
  if (dots == nullptr) lanes = nullptr;
  if (lanes != nullptr) {
    for (int64_t k = 0; k < kLanes * (t + 1); ++k) lanes[k] = 0.0f;
  }
  ByRows<MaskedWeightGradientKernel>(m, dy, x, m, out, in, w, c_t, own_grad, own, previous, t,
                                     lanes, lanes == nullptr ? nullptr : lanes + kLanes * (t + 1));
  if (lanes == nullptr) return;
  for (int j = 0; j <= t; ++j) {
    double s = 0.0;
    for (int64_t k = 0; k < kLanes; ++k) s += lanes[j * kLanes + k];
    dots[j] = s;
  }
}

void MaskedWeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                              const float* w, float c_t, float* own_grad, const float* own,
                              const float* previous, int t, int64_t o_begin, int64_t o_end,
                              float* row_sums, float* row_tails, float* d_row) {
  ByRows<MaskedWeightGradientRowsKernel>(m, dy, x, m, out, in, w, c_t, own_grad, own, previous, t,
                                         o_begin, o_end, row_sums, row_tails, d_row);
}

void ReduceMaskedDots(const float* row_sums, const float* row_tails, const float* own,
                      const float* previous, int64_t out, int64_t in, int t, int j_begin, int j_end,
                      double* dots) {
  const int64_t n = out * in;
  const int64_t main = in / kLanes * kLanes;
  const int64_t tail = in - main;
  for (int j = j_begin; j < j_end; ++j) {
    const float* src = j < t ? previous + j * n : own;
    V8f acc{};
    for (int64_t o = 0; o < out; ++o) {
      V8f sum = acc + Load(row_sums + (o * (t + 1) + j) * kLanes);
      for (int64_t i = main; i < in; ++i) {
        sum[0] = std::fma(row_tails[o * tail + (i - main)], src[o * in + i], sum[0]);
      }
      acc = sum;
    }
    double s = 0.0;
    for (int64_t k = 0; k < kLanes; ++k) s += acc[k];
    dots[j] = s;
  }
}
