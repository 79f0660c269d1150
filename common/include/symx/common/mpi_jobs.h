// A shared job queue over the ranks of an MpiWorld: rank 0 holds the jobs and
// hands them out one at a time as ranks ask (jobs differ in cost); every other
// rank runs them on its own threads and sends each result back to rank 0,
// which alone writes files (no shared file system is assumed).
#pragma once

#include <functional>
#include <string>

#include "symx/common/mpi_world.h"

namespace symx {

// Rank 0's side. Called on ServeJobs' thread:
struct RankZeroJobs {
  // the next job for another rank: its index and payload; false when none is left
  std::function<bool(int* index, std::string* payload)> take;
  // a rank's result for job `index`; may throw, which counts as that rank's error
  std::function<void(int rank, int index, const std::string& result)> result;
  // a rank failed ("rank N: ..." is up to the handler)
  std::function<void(int rank, const std::string& error)> error;
  // what a rank says of its plan before it asks for a job (the `hello` of
  // WorkForRankZero); may throw, which counts as that rank's error; optional
  std::function<void(int rank, const std::string& hello)> hello;
};

// Rank 0: starts the other ranks, then answers them until every one has said
// it is done (after `take` returned false to each of its threads, or after an
// error). Blocks: run it beside rank 0's own workers.
void ServeJobs(MpiWorld& world, const RankZeroJobs& jobs);

// Rank 0, when it fails before ServeJobs: the other ranks end (exit 1, silently).
void EndBeforeStart(MpiWorld& world);

// Any other rank: waits for rank 0, then runs `threads` threads, each taking
// jobs and sending back what work(index, payload, &result) leaves in result.
// work returns false when stopped (a signal): that thread asks for no more.
// The first exception is sent to rank 0 as this rank's error and ends its
// threads; so is a non-empty setup_error (this rank could not load the run),
// at once. Otherwise `hello` goes to rank 0 before the first ask (so that rank
// 0 can check the plans agree even when this rank gets no job). Returns 0 even
// then: rank 0 reports every error and exits with 1 (a rank exiting with 1
// first would have mpirun kill rank 0 before it says why).
int WorkForRankZero(MpiWorld& world, int threads,
                    const std::function<bool(int index, const std::string& payload, std::string* result)>& work,
                    const std::string& setup_error, const std::string& hello);

}  // namespace symx
