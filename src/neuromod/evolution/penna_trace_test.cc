// PENN-A's fitness evaluation against a trace recorded with the authors' code (thesis §3.4;
// dlpbc/penn-a 1f11e03, `core/agent.py` Agent, `utils/ctgraph/utils.py` evaluate_agents /
// run_episode on `envs_config/ctgraph/graph_depth2.json`). The fixture
// (testdata/penna_trace_d2.json) is written by tools/golden/penna_trace.py: for six genomes
// (hand-written and drawn by the reference, with and without modulatory neurons, one with 11
// non-input neurons) over a full 4 × 100-episode schedule with its goal switches, with the
// reference's transmission noise (numpy's global stream, replayed here with NumpyRandomState).
// Checked: the CT-graph images, the latent transform, the phenotype, and per step the
// observation, the noisy output, the action and reward, per episode every neuron's summed
// activation and modulation, the summed |ΔW| and Σ|W|, the full weight matrix and activations
// of three episodes, the trial rewards and the fitness.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/random/numpy_random_state.h"
#include "neuromod/evolution/evaluate.h"
#include "neuromod/evolution/features.h"
#include "neuromod/evolution/task_env.h"

namespace neuromod::evolution {
namespace {
namespace penna_trace_test {

const Json& Fixture() {
  static const Json fixture = [] {
    std::ifstream in(std::string(NEUROMOD_SOURCE_DIR) +
                     "/src/neuromod/evolution/testdata/penna_trace_d2.json");
    std::stringstream ss;
    ss << in.rdbuf();
    return Json::parse(ss.str());
  }();
  return fixture;
}

// |a − b| ≤ tol · max(|b|, floor).
::testing::AssertionResult Close(double a, double b, double tol, double floor = 1e-3) {
  if (std::abs(a - b) <= tol * std::max(std::abs(b), floor)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs reference " << b << " (diff " << a - b << ")";
}

// numpy's np.random.uniform(−ν, ν, size=n) on the legacy global stream: low + range·u.
class NumpyNoise : public NoiseSource {
 public:
  NumpyNoise(uint32_t seed, double amplitude) : rng_(seed), amplitude_(amplitude) {}
  void Fill(double* out, int n) override {
    const double range = amplitude_ - (-amplitude_);
    for (int i = 0; i < n; ++i) out[i] = -amplitude_ + range * rng_.RandomSample();
  }

 private:
  NumpyRandomState rng_;
  double amplitude_;
};

struct StepRecord {
  int trial, episode, step, observation;
  double y;
  int64_t action;
  double reward;
  std::vector<double> outputs, modulation, weights;  // weights: rows × targets
  double dw = 0.0;                                   // Σ|W − W before the step|
};

class Recorder : public StepObserver {
 public:
  explicit Recorder(const Phenotype& p) : p_(p) {}
  void OnStep(int trial, int episode, int step, int observation, double y, int64_t action,
              const Network& net, double reward) override {
    StepRecord r{trial, episode, step, observation, y, action, reward, {}, {}, {}};
    r.outputs.assign(net.outputs().begin(), net.outputs().end());
    r.modulation.assign(net.modulation().begin(), net.modulation().end());
    for (int j = 0; j < p_.rows; ++j) {
      for (int i = 0; i < p_.targets; ++i) r.weights.push_back(net.weight(j, i));
    }
    const bool first = steps.empty() || steps.back().trial != trial;
    for (size_t k = 0; k < r.weights.size(); ++k) {
      const double before =
          first ? p_.weight(static_cast<int>(k) / p_.targets, static_cast<int>(k) % p_.targets)
                : steps.back().weights[k];
      r.dw += std::abs(r.weights[k] - before);
    }
    steps.push_back(std::move(r));
  }
  std::vector<StepRecord> steps;

 private:
  const Phenotype& p_;
};

Genome GenomeOf(const Json& g, int num_inputs) {
  Genome genome;
  genome.num_inputs = num_inputs;
  genome.num_outputs = 1;
  for (int t : g["types"]) genome.types.push_back(static_cast<NeuronType>(t));
  genome.weights = g["weights"].get<std::vector<double>>();
  const auto rule = g["rule"].get<std::vector<double>>();
  for (int i = 0; i < kRuleGenes; ++i)
    genome.rule[static_cast<size_t>(i)] = rule[static_cast<size_t>(i)];
  return genome;
}

InputTable InputsFromLatents(const Json& f, int num_ids) {
  InputTable table{f["num_inputs"].get<int>(), {}};
  table.values.assign(static_cast<size_t>(num_ids * table.num_inputs), 0.0f);
  for (const auto& [id, latent] : f["latents"].items()) {
    const auto z = latent.get<std::vector<float>>();
    LatentToInput(z, std::span<float>(table.values)
                         .subspan(static_cast<size_t>(std::stoi(id) * table.num_inputs), z.size()));
  }
  return table;
}

// The reference's own network inputs (its float32 latent transform, numpy's float32 log).
InputTable InputsOfReference(const Json& f, int num_ids) {
  InputTable table{f["num_inputs"].get<int>(), {}};
  table.values.assign(static_cast<size_t>(num_ids * table.num_inputs), 0.0f);
  for (const auto& [id, x] : f["inputs"].items()) {
    const auto v = x.get<std::vector<float>>();
    std::copy(v.begin(), v.end(),
              table.values.begin() + static_cast<ptrdiff_t>(std::stoi(id) * table.num_inputs));
  }
  return table;
}

std::vector<Trial> ScheduleOf(const Json& f) {
  std::vector<Trial> schedule;
  for (const auto& t : f["schedule"]) {
    schedule.push_back({t["goals"].get<std::vector<int>>(), {t["switch"].get<int>()}});
  }
  return schedule;
}

std::unique_ptr<TaskEnvironment> PennaD2() {
  return MakeTaskEnvironment("ctgraph", LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) +
                                                     "/configs/envs/ctgraph/penna_d2.yaml"));
}

TEST(PennaTrace, ObservationsAreTheReferenceImages) {
  const Json& f = Fixture();
  auto env = PennaD2();
  for (const auto& [id, pixels] : f["observations"].items()) {
    const auto expected = pixels.get<std::vector<int>>();
    const auto ours = env->observation(std::stoi(id));
    ASSERT_EQ(ours.size(), expected.size()) << "observation " << id;
    for (size_t k = 0; k < ours.size(); ++k) {
      EXPECT_EQ(static_cast<int>(ours[k]), expected[k]) << "observation " << id << " pixel " << k;
    }
  }
}

TEST(PennaTrace, LatentTransformMatches) {
  const Json& f = Fixture();
  const InputTable table = InputsFromLatents(f, PennaD2()->num_observations());
  for (const auto& [id, expected] : f["inputs"].items()) {
    const auto x = expected.get<std::vector<double>>();
    for (size_t k = 0; k < x.size(); ++k) {
      EXPECT_TRUE(Close(table.row(std::stoi(id))[k], x[k], 1e-6, 1e-6))
          << "input " << id << "/" << k;
    }
  }
}

TEST(PennaTrace, PhenotypeMatches) {
  const Json& f = Fixture();
  for (const Json& g : f["genomes"]) {
    const Genome genome = GenomeOf(g, f["num_inputs"].get<int>());
    const Phenotype p = MakePhenotype(genome);
    const auto born = g["born_weights"].get<std::vector<double>>();
    ASSERT_EQ(born.size(), static_cast<size_t>(p.rows * p.targets)) << g["name"];
    for (int j = 0; j < p.rows; ++j) {
      for (int i = 0; i < p.targets; ++i) {
        EXPECT_EQ(p.weight(j, i), static_cast<float>(born[static_cast<size_t>(j * p.targets + i)]))
            << g["name"] << " W[" << j << "][" << i << "]";
      }
    }
    // A..D, η: within one float32 ulp. The reference cubes its float32 rule genes with numpy's
    // float32 power, which on AVX-512 machines is numpy's own SIMD (SVML) routine and can be one
    // ulp off glibc's powf (0.6³: 0.21600004 vs 0.21600002); the trace below uses its values.
    const auto rule = g["rule_phenotype"].get<std::vector<double>>();
    const float ours[kRuleGenes] = {p.a, p.b, p.c, p.d, p.eta};
    for (int k = 0; k < kRuleGenes; ++k) {
      const auto ref = static_cast<float>(rule[static_cast<size_t>(k)]);
      EXPECT_LE(std::abs(ours[k] - ref), std::abs(std::nextafter(ref, 2 * ref + 1) - ref))
          << g["name"] << " rule " << k << ": " << ours[k] << " vs " << ref;
    }
  }
}

// The phenotype of genome `g` with the reference's rule coefficients (see PhenotypeMatches).
Phenotype ReferencePhenotype(const Json& g, int num_inputs) {
  Phenotype p = MakePhenotype(GenomeOf(g, num_inputs));
  const auto rule = g["rule_phenotype"].get<std::vector<double>>();
  p.a = static_cast<float>(rule[0]);
  p.b = static_cast<float>(rule[1]);
  p.c = static_cast<float>(rule[2]);
  p.d = static_cast<float>(rule[3]);
  p.eta = static_cast<float>(rule[4]);
  return p;
}

// Runs genome `g` of the fixture through EvaluateIndividual with the reference's noise and
// compares the whole trace with relative tolerance `tol`.
void CheckTrace(const Json& f, const Json& g, Precision precision, double tol) {
  SCOPED_TRACE(g["name"].get<std::string>());
  auto env = PennaD2();
  const InputTable inputs = InputsOfReference(f, env->num_observations());
  const Phenotype p = ReferencePhenotype(g, f["num_inputs"].get<int>());
  Network net(64, precision);
  Recorder recorder(p);
  NumpyNoise noise(g["noise_seed"].get<uint32_t>(), f["noise"].get<double>());
  EvaluationOptions options;
  options.passes = f["passes"].get<int>();
  const int episodes = f["episodes"].get<int>();
  const auto result = EvaluateIndividual(p, *env, ScheduleOf(f), episodes, inputs, options, 0, net,
                                         nullptr, &recorder, &noise);

  // Group our steps by episode.
  std::vector<std::vector<const StepRecord*>> by_episode(g["episodes"].size());
  for (const auto& s : recorder.steps) {
    by_episode[static_cast<size_t>(s.trial * episodes + s.episode)].push_back(&s);
  }
  size_t e = 0;
  for (const Json& ep : g["episodes"]) {
    const auto& ours = by_episode[e];
    const std::string where = "trial " + std::to_string(e / static_cast<size_t>(episodes)) +
                              " episode " + std::to_string(e % static_cast<size_t>(episodes));
    const auto obs = ep["obs"].get<std::string>();
    const auto actions = ep["act"].get<std::string>();
    ASSERT_EQ(ours.size(), actions.size()) << where;
    double reward = 0.0, y = 0.0, o = 0.0, m = 0.0, dw = 0.0, o_abs = 0.0, m_abs = 0.0;
    for (size_t k = 0; k < ours.size(); ++k) {
      ASSERT_EQ(ours[k]->observation, obs[k] - 'a') << where << " step " << k;
      ASSERT_EQ(ours[k]->action, actions[k] - '0') << where << " step " << k;
      reward += ours[k]->reward;
      y += ours[k]->y;
      dw += ours[k]->dw;
      for (size_t i = 0; i < ours[k]->outputs.size(); ++i) {
        o += static_cast<double>(i + 1) * ours[k]->outputs[i];
        m += static_cast<double>(i + 1) * ours[k]->modulation[i];
        o_abs += static_cast<double>(i + 1) * std::abs(ours[k]->outputs[i]);
        m_abs += static_cast<double>(i + 1) * std::abs(ours[k]->modulation[i]);
      }
    }
    EXPECT_DOUBLE_EQ(reward, ep["r"].get<double>()) << where;
    EXPECT_TRUE(Close(y, ep["y"].get<double>(), tol)) << where << " Σ y";
    // The checksums cancel: relative to the summed magnitudes of their terms (the activations
    // read back are float copies of the float64 state).
    EXPECT_TRUE(Close(o, ep["o"].get<double>(), tol, o_abs)) << where << " activations";
    EXPECT_TRUE(Close(m, ep["m"].get<double>(), tol, m_abs)) << where << " modulations";
    EXPECT_TRUE(Close(dw, ep["dw"].get<double>(), tol)) << where << " Σ|ΔW|";
    double w_abs = 0.0;
    for (double w : ours.back()->weights) w_abs += std::abs(w);
    EXPECT_TRUE(Close(w_abs, ep["w"].get<double>(), tol)) << where << " Σ|W|";
    ++e;
  }
  for (const Json& d : g["detail"]) {
    const auto& ours = by_episode[d["trial"].get<size_t>() * static_cast<size_t>(episodes) +
                                  d["episode"].get<size_t>()];
    ASSERT_EQ(ours.size(), d["y"].size());
    for (size_t k = 0; k < ours.size(); ++k) {
      EXPECT_TRUE(Close(ours[k]->y, d["y"][k].get<double>(), tol)) << "detail step " << k << " y";
      const auto o = d["o"][k].get<std::vector<double>>();
      const auto mod = d["mod"][k].get<std::vector<double>>();
      for (size_t i = 0; i < o.size(); ++i) {
        EXPECT_TRUE(Close(ours[k]->outputs[i], o[i], tol)) << "detail step " << k << " o" << i;
        EXPECT_TRUE(Close(ours[k]->modulation[i], mod[i], tol)) << "detail step " << k << " m" << i;
      }
      if (!d.contains("w")) continue;
      const auto w = d["w"][k].get<std::vector<double>>();
      if (std::getenv("PENNA_TRACE_DEBUG") != nullptr) {
        for (size_t c = 0; c < w.size(); ++c) {
          const float a = static_cast<float>(ours[k]->weights[c]), b = static_cast<float>(w[c]);
          if (a != b) {
            int32_t ia, ib;
            std::memcpy(&ia, &a, 4);
            std::memcpy(&ib, &b, 4);
            std::printf("episode %d step %zu W%zu ours %.9g ref %.9g ulps %d\n",
                        d["episode"].get<int>(), k, c, a, b, ia - ib);
          }
        }
      }
      for (size_t c = 0; c < w.size(); ++c) {
        EXPECT_TRUE(Close(ours[k]->weights[c], w[c], tol)) << "detail step " << k << " W" << c;
      }
    }
  }
  EXPECT_TRUE(Close(result.fitness, g["fitness"].get<double>(), 1e-12)) << "fitness";
}

TEST(PennaTrace, ReferencePrecisionReproducesEveryNumber) {
  const Json& f = Fixture();
  for (const Json& g : f["genomes"]) CheckTrace(f, g, Precision::kReference, 1e-6);
}

}  // namespace penna_trace_test
}  // namespace
}  // namespace neuromod::evolution
