// A small CAVIA configuration on the depth-2 meta-RL CT-graph (thesis §4.6.1), shared by the
// meta-RL job and run tests: a few iterations of tiny batches and a tiny policy, so a whole
// meta-training run with its meta-tests and checkpoints takes well under a second.
#ifndef NEUROMOD_TESTS_TESTING_METARL_FIXTURES_H_
#define NEUROMOD_TESTS_TESTING_METARL_FIXTURES_H_

#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/systems/metarl/metarl_config.h"

namespace neuromod::testing {

// 6 iterations of 3 tasks × 4 trajectories, a meta-test every 2 and a checkpoint every 3.
inline metarl::MetaRlConfig SmallCtMetaRlConfig() {
  metarl::MetaRlConfig c = metarl::MetaRlSchema().Parse(ParseYaml(R"(
env: ctgraph
iterations: 6
meta_batch: 3
batch: 4
test_every: 2
test_tasks: 2
test_batch: 3
checkpoint_interval: 3
policy: {context_size: 2, hidden_size: 12, nm_size: 3}
)"));
  c.env_config =
      LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/metarl_d2.yaml");
  return c;
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_TESTS_TESTING_METARL_FIXTURES_H_
