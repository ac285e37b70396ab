#include "neuromod/systems/metarl/cavia/representations.h"

#include <algorithm>

#include "neuromod/core/error.h"
#include "neuromod/metrics/cka.h"

namespace neuromod::metarl {

nlohmann::json RepresentationSimilarity::ToJson() const {
  nlohmann::json j = {{"tasks", tasks},
                      {"updates", updates},
                      {"layers", layers},
                      {"kinds", kinds},
                      {"samples", samples}};
  j["cka"] = cka;
  return j;
}

RepresentationSimilarity AnalyseRepresentations(const MlpLayout& layout,
                                                std::span<const float> theta,
                                                const MetaTestResult& result,
                                                int64_t trajectories) {
  NEUROMOD_CHECK(!result.rollouts.empty(), "representation analysis needs the kept rollouts");
  const MlpSpec& spec = layout.spec();
  const bool soft = spec.gate == nn::NMGate::kSoft;
  const bool cavia = spec.context_dim > 0;
  RepresentationSimilarity out;
  out.tasks = static_cast<int64_t>(result.tasks.size());
  out.updates = static_cast<int64_t>(result.rollouts.size());
  out.layers = static_cast<int64_t>(layout.hidden().size());
  out.kinds = {"output"};
  if (spec.neuromodulated()) out.kinds.insert(out.kinds.end(), {"modulators", "gate"});
  MlpEngine engine(layout);
  MlpActivations act;
  for (int64_t k = 0; k < out.updates; ++k) {
    const auto& batches = result.rollouts[static_cast<size_t>(k)];
    int64_t steps = 0;
    for (const auto& r : batches) steps = std::max(steps, r.steps);
    const int64_t b_used = std::min<int64_t>(trajectories, batches.front().batch);
    const int64_t rows = steps * b_used;
    // activities[layer][kind][task]: rows × width values.
    std::vector<std::vector<std::vector<std::vector<float>>>> activities(
        static_cast<size_t>(out.layers),
        std::vector<std::vector<std::vector<float>>>(out.kinds.size()));
    std::vector<float> obs(static_cast<size_t>(rows * spec.obs_dim));
    for (int64_t i = 0; i < out.tasks; ++i) {
      const TaskRollouts& r = batches[static_cast<size_t>(i)];
      std::vector<float> valid(static_cast<size_t>(rows), 0.0f);
      std::fill(obs.begin(), obs.end(), 0.0f);
      for (int64_t t = 0; t < r.steps; ++t) {
        for (int64_t b = 0; b < b_used; ++b) {
          const int64_t src = t * r.batch + b, dst = t * b_used + b;
          valid[static_cast<size_t>(dst)] = r.mask[static_cast<size_t>(src)];
          std::copy_n(r.observations.begin() + src * spec.obs_dim, spec.obs_dim,
                      obs.begin() + dst * spec.obs_dim);
        }
      }
      const float* point =
          cavia ? theta.data()
                : result.parameters[static_cast<size_t>(k)][static_cast<size_t>(i)].data();
      const float* context =
          cavia ? result.contexts[static_cast<size_t>(k)].data() + i * spec.context_dim : nullptr;
      engine.Forward(point, context, obs.data(), rows, act);
      for (int64_t l = 0; l < out.layers; ++l) {
        const auto& L = act.layers[static_cast<size_t>(l)];
        const int64_t width = layout.hidden()[static_cast<size_t>(l)].out;
        const int64_t nm = layout.hidden()[static_cast<size_t>(l)].nm;
        for (size_t kind = 0; kind < out.kinds.size(); ++kind) {
          const float* src = kind == 0   ? L.y.data()
                             : kind == 1 ? L.h.data()
                                         : (soft ? L.s.data() : L.g.data());
          const int64_t w = kind == 1 ? nm : width;
          std::vector<float> rep(src, src + rows * w);
          for (int64_t row = 0; row < rows; ++row) {  // zeros past an episode's end
            if (valid[static_cast<size_t>(row)] == 0.0f) {
              std::fill_n(rep.begin() + row * w, w, 0.0f);
            }
          }
          activities[static_cast<size_t>(l)][kind].push_back(std::move(rep));
        }
      }
    }
    std::vector<std::vector<std::vector<double>>> per_layer;
    for (int64_t l = 0; l < out.layers; ++l) {
      std::vector<std::vector<double>> per_kind;
      for (size_t kind = 0; kind < out.kinds.size(); ++kind) {
        const int64_t w = kind == 1 ? layout.hidden()[static_cast<size_t>(l)].nm
                                    : layout.hidden()[static_cast<size_t>(l)].out;
        std::vector<metrics::Representation> reps;
        for (const auto& a : activities[static_cast<size_t>(l)][kind]) {
          reps.push_back({a, rows, w});
        }
        per_kind.push_back(metrics::LinearCkaMatrix(reps));
      }
      per_layer.push_back(std::move(per_kind));
    }
    out.cka.push_back(std::move(per_layer));
    out.samples = rows;
  }
  return out;
}

}  // namespace neuromod::metarl
