// Distribution of an evolutionary population over processes (MPI ranks), so that
// `mpirun -np K neuromod run penna-ct-d2` evaluates K blocks of individuals side by side. Every
// rank holds the whole population, evaluates the contiguous block BlockOf(rank), and the
// fitness values and observation records are gathered to every rank in individual order; every
// rank then performs the same selection, reproduction and autoencoder training from the same
// seeds, so the run is identical to a single-process one (each individual's noise comes from
// its own derived stream, never from a rank- or thread-dependent one).
//
// Built with OpenMPI when CMake finds it (cmake/NeuromodMpi.cmake, NEUROMOD_HAVE_MPI); MPI is
// initialised only when the process was started by mpirun, otherwise World() is the
// single-process communicator.
#ifndef NEUROMOD_EVOLUTION_COMMUNICATOR_H_
#define NEUROMOD_EVOLUTION_COMMUNICATOR_H_

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace neuromod::evolution {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  // Every rank passes its block; every rank receives the concatenation in rank order.
  virtual std::vector<double> AllGather(std::span<const double> mine);
  virtual std::vector<int64_t> AllGather(std::span<const int64_t> mine);
  virtual std::vector<uint16_t> AllGather(std::span<const uint16_t> mine);

  // [begin, end) of the individuals rank `rank` evaluates out of `n`.
  std::pair<int, int> BlockOf(int rank, int n) const {
    return {static_cast<int>(static_cast<int64_t>(n) * rank / size()),
            static_cast<int>(static_cast<int64_t>(n) * (rank + 1) / size())};
  }
};

// The process's communicator: MPI_COMM_WORLD under mpirun (when built with MPI), else a
// single-process one. Initialises MPI on first use and finalises it at exit.
Communicator& WorldCommunicator();
// True if this build can distribute over MPI.
bool MpiAvailable();

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_COMMUNICATOR_H_
