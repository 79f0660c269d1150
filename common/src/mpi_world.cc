#include "symx/common/mpi_world.h"

#include <sched.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#ifdef SYMX_WITH_MPI
#include <mpi.h>
#endif

namespace symx {
namespace {

// the world size mpirun (OpenMPI), or a PMI launcher (srun, MPICH), gave this process; 0 if none
int LaunchedSize() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0') return std::atoi(value);
  }
  return std::getenv("PMIX_RANK") != nullptr ? 2 : 0;  // PMIx without its size: more than one, say
}

}  // namespace

std::string MpiWorld::MissingMpi(bool* quiet) {
  *quiet = false;
#ifdef SYMX_WITH_MPI
  return "";
#else
  if (LaunchedSize() <= 1) return "";
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0' && std::string(value) != "0") *quiet = true;
  }
  const bool sized = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_SIZE");
  return (sized ? "started by mpirun for " + std::to_string(LaunchedSize()) + " ranks"
                : std::string("started by an MPI launcher")) +
         ", but this symx was built without MPI; install it (apt-get install libopenmpi-dev "
         "openmpi-bin) and rebuild (cmake finds it; SYMX_WITH_MPI=ON)";
#endif
}

std::string MpiWorld::BindingWarning(int threads) const {
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  if (!distributed() || sched_getaffinity(0, sizeof cpus, &cpus) != 0) return "";
  const int cores = CPU_COUNT(&cpus);
  if (cores >= threads) return "";
  return "warning: rank 0 may use " + std::to_string(cores) + (cores == 1 ? " core" : " cores") + " but runs " +
         std::to_string(threads) + " threads (mpirun binds ranks to cores); give mpirun --bind-to none, or fewer threads";
}

#ifdef SYMX_WITH_MPI

MpiWorld::MpiWorld(bool use_mpi) {
  if (!use_mpi || LaunchedSize() == 0) return;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) throw std::runtime_error("MPI: initialized twice in one process");
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI: MPI_Init_thread failed");
  }
  started_ = true;
  if (provided < MPI_THREAD_SERIALIZED) {
    throw std::runtime_error("MPI: this MPI library offers no MPI_THREAD_SERIALIZED (threads that send in turn)");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiWorld::~MpiWorld() {
  if (started_) MPI_Finalize();
}

void MpiWorld::Send(int to, int tag, const std::string& bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD) != MPI_SUCCESS) {
    throw std::runtime_error("MPI: cannot send to rank " + std::to_string(to));
  }
}

std::string MpiWorld::Receive(int from, int tag, int* source, int* got_tag) {
  const int want_from = from < 0 ? MPI_ANY_SOURCE : from, want_tag = tag < 0 ? MPI_ANY_TAG : tag;
  for (int idle = 0;; ++idle) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(want_from, want_tag, MPI_COMM_WORLD, &flag, &status);
      if (flag) {
        int count = 0;
        MPI_Get_count(&status, MPI_BYTE, &count);
        std::string bytes(static_cast<std::size_t>(count), '\0');
        MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (source != nullptr) *source = status.MPI_SOURCE;
        if (got_tag != nullptr) *got_tag = status.MPI_TAG;
        return bytes;
      }
    }
    // a blocking MPI_Recv would spin on a core; a short sleep costs ~1 ms per message
    std::this_thread::sleep_for(std::chrono::microseconds(idle < 100 ? 50 : 1000));
  }
}

#else  // a build without MPI: always a world of one

MpiWorld::MpiWorld(bool) {}
MpiWorld::~MpiWorld() {}
void MpiWorld::Send(int to, int, const std::string&) {
  throw std::runtime_error("MPI: no rank " + std::to_string(to) + " in a build without MPI");
}
std::string MpiWorld::Receive(int from, int, int*, int*) {
  throw std::runtime_error("MPI: no rank " + std::to_string(from) + " in a build without MPI");
}

#endif

}  // namespace symx
