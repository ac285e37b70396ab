// Linear centred kernel alignment (Kornblith et al. 2019), the representation-similarity index of
// thesis §4.6.2 (Figs. 4.8–4.12, 4.14–4.26): for representations X ∈ R^{n×p₁}, Y ∈ R^{n×p₂} of
// the same n samples (rows aligned), with column means removed,
//
//   CKA(X, Y) = ‖Ycᵀ Xc‖²_F / (‖Xcᵀ Xc‖_F · ‖Ycᵀ Yc‖_F) = ⟨Kx, Ky⟩_F / (‖Kx‖_F ‖Ky‖_F),
//
// with Kx = Xc Xcᵀ the centred linear Gram matrix of the samples. It is 1 for identical
// representations and invariant to isotropic scaling, orthogonal transforms and offsets. The
// authors' code has no CKA (dlpbc/nm-metarl e90252a; docs/metarl.md, "Reference facts used"); the
// sample alignment the analysis uses is documented where it is built (docs/metarl.md). Torch-free;
// computed in double, in feature space or sample space, whichever is cheaper. A representation with
// no variance (all rows equal) has no defined CKA: the result is NaN.
#ifndef NEUROMOD_METRICS_CKA_H_
#define NEUROMOD_METRICS_CKA_H_

#include <cstdint>
#include <span>
#include <vector>

namespace neuromod::metrics {

// A row-major n × p block of float values.
struct Representation {
  std::span<const float> values;
  int64_t samples = 0;   // n
  int64_t features = 0;  // p
};

double LinearCka(const Representation& x, const Representation& y);

// The symmetric K × K matrix (row-major) of LinearCka between every pair of K representations of
// the same samples (the tasks × tasks heatmaps). Diagonal entries are 1 (NaN for a representation
// without variance).
std::vector<double> LinearCkaMatrix(const std::vector<Representation>& representations);

}  // namespace neuromod::metrics

#endif  // NEUROMOD_METRICS_CKA_H_
