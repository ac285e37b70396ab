// Representation similarity between tasks (thesis §4.6.2, Figs. 4.8–4.12, 4.14–4.26): for every
// meta-test update step k and hidden layer l, the linear CKA (metrics/cka.h) between the layer's
// activities on different tasks, as tasks × tasks matrices, for three activities: the layer
// output y ("output"), the neuromodulators h_m = ReLU(W_g x + b_g) ("modulators"; the thesis's
// g) and the gate g applied to the standard neurons ("gate"; the thesis's h^m, which Figs. 4.10–
// 4.12 show). SPN layers have only the output.
//
// The reference has no CKA code (dlpbc/nm-metarl e90252a; docs/metarl.md, "Reference facts used");
// its analysis mode saves per-step activities as [tasks, T, batch, features] with zeros beyond an
// episode's end. The alignment chosen here follows that format: sample (t, b) of task i is aligned
// with sample (t, b) of task j — the same time step of the same trajectory slot — for t below the
// longest trajectory of the update step (over all tasks) and the first `trajectories` trajectories,
// steps past an episode's end contributing zero vectors. The activities are recomputed with the
// engine from the stored observations and the context (or adapted parameters) each batch was
// sampled with.
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_REPRESENTATIONS_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_REPRESENTATIONS_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "neuromod/systems/metarl/cavia/meta_tester.h"

namespace neuromod::metarl {

struct RepresentationSimilarity {
  int64_t tasks = 0, updates = 0, layers = 0;
  std::vector<std::string> kinds;  // "output", and for NPNs "modulators", "gate"
  // [update][layer][kind][task × task], row-major matrices.
  std::vector<std::vector<std::vector<std::vector<double>>>> cka;
  int64_t samples = 0;  // rows per representation at the last update

  const std::vector<double>& Matrix(int64_t update, int64_t layer, size_t kind) const {
    return cka[static_cast<size_t>(update)][static_cast<size_t>(layer)][kind];
  }
  nlohmann::json ToJson() const;
};

// `result` must come from a MetaTester run with keep_rollouts.
RepresentationSimilarity AnalyseRepresentations(const MlpLayout& layout,
                                                std::span<const float> theta,
                                                const MetaTestResult& result, int64_t trajectories);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_REPRESENTATIONS_H_
