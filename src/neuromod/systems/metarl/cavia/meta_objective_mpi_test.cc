// The meta-update split over MPI ranks (meta_objective.h: ranks take blocks of the task lanes,
// the lanes' sums are gathered and added in lane order): `mpirun -np 2` of short CAVIA runs gives
// the same parameters, bit for bit, as one process — CT-graph (aggregated rows, shared pre-update
// rows) and 2D navigation (dense rows, explicit Jacobians).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/systems/metarl/cavia/meta_trainer.h"

namespace neuromod::metarl {
namespace {
namespace meta_objective_mpi_test {

std::string Transcript(evolution::Communicator* comm) {
  std::ostringstream out;
  out << std::hexfloat;
  for (bool navigation : {false, true}) {
    MlpSpec spec;
    spec.obs_dim = navigation ? 2 : 17;
    spec.context_dim = 3;
    spec.hidden = {12, 9};
    spec.nm_size = 3;
    spec.gate = navigation ? nn::NMGate::kSoft : nn::NMGate::kHard;
    spec.head = navigation ? HeadKind::kGaussian : HeadKind::kCategorical;
    spec.action_dim = navigation ? 2 : 3;
    const MlpLayout layout(spec);
    std::vector<float> theta(static_cast<size_t>(layout.size()));
    Rng rng(5);
    for (float& x : theta) x = static_cast<float>(0.3 * rng.Normal());
    MetaTrainerOptions options;
    options.meta_batch = 7;  // four lanes of 1, 2, 2, 2 tasks; unequal rank blocks
    options.batch = 6;
    options.objective.comm = comm;
    EnvironmentFactory make_env;
    if (navigation) {
      make_env = [] { return env::MakeEnvironment("nav2d", Json{{"max_episode_steps", 12}}); };
    } else {
      const Json config =
          LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/metarl_d2.yaml");
      make_env = [config] { return env::MakeEnvironment("ctgraph", config); };
    }
    MetaTrainer trainer(layout, theta, make_env, options, 13);
    for (int i = 0; i < 3; ++i) {
      const IterationStats s = trainer.Iterate(i);
      out << s.trpo.old_loss << ' ' << s.trpo.new_loss << ' ' << s.trpo.kl << '\n';
    }
    for (float x : trainer.theta()) out << x << ' ';
    out << '\n';
  }
  return out.str();
}

// Runs only as an mpirun rank started by the test below.
TEST(MetaObjectiveMpi, Worker) {
  const char* path = std::getenv("NEUROMOD_METARL_MPI_OUT");
  if (path == nullptr) GTEST_SKIP() << "started by TwoRanksMatchOneProcess under mpirun";
  auto& world = evolution::WorldCommunicator();
  ASSERT_EQ(world.size(), 2);
  const std::string transcript = Transcript(&world);
  if (world.rank() == 0) std::ofstream(path) << transcript;
}

TEST(MetaObjectiveMpi, TwoRanksMatchOneProcess) {
  if (!evolution::MpiAvailable()) GTEST_SKIP() << "built without MPI";
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  if (std::getenv("NEUROMOD_METARL_MPI_OUT") != nullptr) GTEST_SKIP();
  const std::string expected = Transcript(nullptr);
  const auto out = std::filesystem::temp_directory_path() /
                   ("metarl_mpi_" + std::to_string(::getpid()) + ".txt");
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string command =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 NEUROMOD_METARL_MPI_OUT=" +
      out.string() + " mpirun --oversubscribe --bind-to none -np 2 " + self +
      " --gtest_filter=MetaObjectiveMpi.Worker > " + out.string() + ".log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command << "\n"
                                             << std::ifstream(out.string() + ".log").rdbuf();
  std::stringstream got;
  got << std::ifstream(out).rdbuf();
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(got.str(), expected);
  std::filesystem::remove(out);
  std::filesystem::remove(out.string() + ".log");
}

}  // namespace meta_objective_mpi_test
}  // namespace
}  // namespace neuromod::metarl
