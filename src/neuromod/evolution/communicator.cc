#include "neuromod/evolution/communicator.h"

#include <cstdlib>

#include "neuromod/core/error.h"

#ifdef NEUROMOD_HAVE_MPI
// The C API only: OpenMPI's deprecated C++ bindings do not compile warning-free.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace neuromod::evolution {

std::vector<double> Communicator::AllGather(std::span<const double> mine) {
  return {mine.begin(), mine.end()};
}
std::vector<int64_t> Communicator::AllGather(std::span<const int64_t> mine) {
  return {mine.begin(), mine.end()};
}
std::vector<uint16_t> Communicator::AllGather(std::span<const uint16_t> mine) {
  return {mine.begin(), mine.end()};
}

#ifdef NEUROMOD_HAVE_MPI
namespace {

void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw RuntimeFailure(internal::Concat("MPI: ", what, " failed"));
}

class MpiCommunicator : public Communicator {
 public:
  MpiCommunicator() {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      int provided = 0;
      Check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
      std::atexit([] {
        int finalized = 0;
        MPI_Finalized(&finalized);
        if (!finalized) MPI_Finalize();
      });
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<double> AllGather(std::span<const double> mine) override {
    return Gather(mine, MPI_DOUBLE);
  }
  std::vector<int64_t> AllGather(std::span<const int64_t> mine) override {
    return Gather(mine, MPI_INT64_T);
  }
  std::vector<uint16_t> AllGather(std::span<const uint16_t> mine) override {
    return Gather(mine, MPI_UINT16_T);
  }

 private:
  template <class T>
  std::vector<T> Gather(std::span<const T> mine, MPI_Datatype type) {
    const int count = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<size_t>(size_));
    Check(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD),
          "MPI_Allgather");
    std::vector<int> displacements(counts.size(), 0);
    int64_t total = 0;
    for (size_t r = 0; r < counts.size(); ++r) {
      displacements[r] = static_cast<int>(total);
      total += counts[r];
    }
    NEUROMOD_CHECK(total < (int64_t{1} << 31), "MPI gather of ", total, " elements");
    std::vector<T> all(static_cast<size_t>(total));
    Check(MPI_Allgatherv(mine.data(), count, type, all.data(), counts.data(), displacements.data(),
                         type, MPI_COMM_WORLD),
          "MPI_Allgatherv");
    return all;
  }
  int rank_ = 0;
  int size_ = 1;
};

bool LaunchedByMpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

}  // namespace
#endif

bool MpiAvailable() {
#ifdef NEUROMOD_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Communicator& WorldCommunicator() {
#ifdef NEUROMOD_HAVE_MPI
  if (LaunchedByMpirun()) {
    static MpiCommunicator world;
    return world;
  }
#endif
  static Communicator single;
  return single;
}

}  // namespace neuromod::evolution
