#include "neuromod/metrics/cka.h"

#include <cmath>
#include <limits>

#include "neuromod/core/error.h"

namespace neuromod::metrics {
namespace {

// X with column means removed, [n, p] in double.
std::vector<double> Centred(const Representation& r) {
  NEUROMOD_CHECK(r.samples > 0 && r.features > 0 &&
                     static_cast<int64_t>(r.values.size()) == r.samples * r.features,
                 "CKA: a representation must be samples × features values");
  const int64_t n = r.samples, p = r.features;
  std::vector<double> out(static_cast<size_t>(n * p));
  std::vector<double> mean(static_cast<size_t>(p), 0.0);
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t k = 0; k < p; ++k) mean[static_cast<size_t>(k)] += r.values[i * p + k];
  }
  for (double& m : mean) m /= static_cast<double>(n);
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t k = 0; k < p; ++k) {
      out[static_cast<size_t>(i * p + k)] = r.values[i * p + k] - mean[static_cast<size_t>(k)];
    }
  }
  return out;
}

// Aᵀ B for A [n, pa], B [n, pb] → [pa, pb].
std::vector<double> CrossProduct(const std::vector<double>& a, int64_t pa,
                                 const std::vector<double>& b, int64_t pb, int64_t n) {
  std::vector<double> out(static_cast<size_t>(pa * pb), 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const double* ar = a.data() + i * pa;
    const double* br = b.data() + i * pb;
    for (int64_t k = 0; k < pa; ++k) {
      const double v = ar[k];
      double* o = out.data() + k * pb;
      for (int64_t l = 0; l < pb; ++l) o[l] += v * br[l];
    }
  }
  return out;
}

// A Aᵀ for A [n, p] → [n, n] (the centred sample Gram matrix).
std::vector<double> SampleGram(const std::vector<double>& a, int64_t n, int64_t p) {
  std::vector<double> out(static_cast<size_t>(n * n));
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = i; j < n; ++j) {
      double s = 0.0;
      for (int64_t k = 0; k < p; ++k) s += a[i * p + k] * a[j * p + k];
      out[static_cast<size_t>(i * n + j)] = s;
      out[static_cast<size_t>(j * n + i)] = s;
    }
  }
  return out;
}

double SquaredNorm(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return s;
}

double Inner(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

double Ratio(double cross, double norm_x, double norm_y) {
  const double denominator = norm_x * norm_y;
  if (!(denominator > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return cross / denominator;
}

}  // namespace

double LinearCka(const Representation& x, const Representation& y) {
  NEUROMOD_CHECK(x.samples == y.samples, "CKA: representations of ", x.samples, " and ", y.samples,
                 " samples");
  const int64_t n = x.samples;
  const auto xc = Centred(x), yc = Centred(y);
  const double cross = SquaredNorm(CrossProduct(yc, y.features, xc, x.features, n));
  return Ratio(cross, std::sqrt(SquaredNorm(CrossProduct(xc, x.features, xc, x.features, n))),
               std::sqrt(SquaredNorm(CrossProduct(yc, y.features, yc, y.features, n))));
}

std::vector<double> LinearCkaMatrix(const std::vector<Representation>& representations) {
  const size_t k = representations.size();
  std::vector<double> out(k * k, 0.0);
  if (k == 0) return out;
  const int64_t n = representations[0].samples;
  int64_t max_features = 0;
  for (const auto& r : representations) {
    NEUROMOD_CHECK(r.samples == n, "CKA: every representation must have the same samples");
    max_features = std::max(max_features, r.features);
  }
  std::vector<std::vector<double>> centred;
  for (const auto& r : representations) centred.push_back(Centred(r));
  // Feature space costs ~n·p² per pair, sample space n²·p per representation plus n² per pair.
  const bool sample_space = max_features * max_features * static_cast<int64_t>(k) > n * n;
  std::vector<std::vector<double>> grams(k);
  std::vector<double> norms(k);
  for (size_t i = 0; i < k; ++i) {
    const int64_t p = representations[i].features;
    grams[i] =
        sample_space ? SampleGram(centred[i], n, p) : CrossProduct(centred[i], p, centred[i], p, n);
    norms[i] = std::sqrt(SquaredNorm(grams[i]));
  }
  for (size_t i = 0; i < k; ++i) {
    out[i * k + i] = Ratio(norms[i] * norms[i], norms[i], norms[i]);
    for (size_t j = i + 1; j < k; ++j) {
      const double cross =
          sample_space ? Inner(grams[i], grams[j])
                       : SquaredNorm(CrossProduct(centred[j], representations[j].features,
                                                  centred[i], representations[i].features, n));
      out[i * k + j] = out[j * k + i] = Ratio(cross, norms[i], norms[j]);
    }
  }
  return out;
}

}  // namespace neuromod::metrics
