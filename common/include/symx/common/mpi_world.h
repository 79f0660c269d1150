// The processes of one `mpirun` (docs/scale-out.md), without mpi.h: rank,
// size, and messages of bytes between ranks. A process not started by mpirun
// (or a build without MPI) is rank 0 of a world of one and calls no MPI at all.
#pragma once

#include <mutex>
#include <string>

namespace symx {

class MpiWorld {
 public:
  // MPI_Init_thread (serialized: any thread may send, one at a time) when this
  // process was started by mpirun or srun and symx was built with MPI.
  // Throws std::runtime_error if MPI cannot start.
  // use_mpi false: a world of one whatever the environment (the Python
  // module, whose process may have MPI of its own).
  explicit MpiWorld(bool use_mpi = true);
  ~MpiWorld();  // MPI_Finalize if it started MPI
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }

  // "" unless this process was started by mpirun for more than one rank and
  // symx was built without MPI: then one line saying how to get it.
  // `quiet` is set on ranks other than 0 (from the launcher's environment), so
  // that one rank says it.
  static std::string MissingMpi(bool* quiet);

  // Under mpirun (distributed): one warning line if this process may run on
  // fewer cores than `threads` (OpenMPI binds each of two ranks to one core
  // unless given --bind-to none); else "".
  std::string BindingWarning(int threads) const;

  // Messages of bytes; safe to call from several threads. Receive waits
  // (polling, so a waiting rank leaves its cores to the others) for the next
  // message from `from` with `tag` (-1: any) and says which it got.
  void Send(int to, int tag, const std::string& bytes);
  std::string Receive(int from, int tag, int* source = nullptr, int* got_tag = nullptr);

 private:
  int rank_ = 0, size_ = 1;
  [[maybe_unused]] bool started_ = false;  // this process called MPI_Init (unused without MPI)
  std::mutex mutex_;  // MPI_THREAD_SERIALIZED: one MPI call at a time
};

}  // namespace symx
