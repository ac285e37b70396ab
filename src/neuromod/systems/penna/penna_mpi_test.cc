// MPI distribution of a population: `mpirun -np 2` of a short run gives the same generations,
// bit for bit, as one process with the same seed (evolution/communicator.h).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/penna/penna.h"

namespace neuromod::systems::penna {
namespace {
namespace penna_mpi_test {

PennaOptions Short() {
  PennaOptions o = CtGraphPreset(
      2, LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/penna_d2.yaml"));
  o.evolution.ga.population = 23;  // not divisible by 2: unequal blocks
  o.evolution.generations = 3;
  o.evolution.schedule.trials = 2;
  o.evolution.schedule.episodes = 30;
  o.autoencoder.epochs = 1;
  return o;
}

// Every generation's statistics (hex floats) and the final population's genes.
std::string Transcript(evolution::Communicator& comm) {
  PennaRun run(Short(), comm);
  std::ostringstream out;
  out << std::hexfloat;
  while (!run.done()) {
    const auto s = run.RunGeneration();
    out << s.generation << ' ' << s.best << ' ' << s.mean << ' ' << s.worst << ' ' << s.steps
        << '\n';
  }
  for (const auto& g : run.evolution().population()) {
    double sum = 0.0;
    for (double w : g.weights) sum += w;
    out << g.rows() << ' ' << sum << '\n';
  }
  return out.str();
}

// Runs only as an mpirun rank started by the test below.
TEST(PennaMpi, Worker) {
  const char* path = std::getenv("NEUROMOD_PENNA_MPI_OUT");
  if (path == nullptr) GTEST_SKIP() << "started by TwoRanksMatchOneProcess under mpirun";
  auto& world = evolution::WorldCommunicator();
  ASSERT_EQ(world.size(), 2);
  const std::string transcript = Transcript(world);
  if (world.rank() == 0) std::ofstream(path) << transcript;
}

TEST(PennaMpi, TwoRanksMatchOneProcess) {
  if (!evolution::MpiAvailable()) GTEST_SKIP() << "built without MPI";
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  if (std::getenv("NEUROMOD_PENNA_MPI_OUT") != nullptr) GTEST_SKIP();
  evolution::Communicator single;
  const std::string expected = Transcript(single);
  const auto out =
      std::filesystem::temp_directory_path() / ("penna_mpi_" + std::to_string(::getpid()) + ".txt");
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string command =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 NEUROMOD_PENNA_MPI_OUT=" +
      out.string() + " mpirun --oversubscribe --bind-to none -np 2 " + self +
      " --gtest_filter=PennaMpi.Worker > " + out.string() + ".log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command << "\n"
                                             << std::ifstream(out.string() + ".log").rdbuf();
  std::stringstream got;
  got << std::ifstream(out).rdbuf();
  EXPECT_EQ(got.str(), expected);
  std::filesystem::remove(out);
  std::filesystem::remove(out.string() + ".log");
}

}  // namespace penna_mpi_test
}  // namespace
}  // namespace neuromod::systems::penna
