// `symx run` on a rank other than 0 of an mpirun (docs/scale-out.md): the
// same config, plugins, models and plan as rank 0 from this node's own files,
// then jobs from rank 0's queue; each job's file goes to rank 0 as a message,
// nothing is written here. Internal to runtime/.
#pragma once

#include <string>

#include "symx/common/mpi_world.h"
#include "symx/runtime/commands.h"

namespace symx {

// 0: errors go to rank 0, which prints them and exits with 1. Prints nothing.
int RunOtherRank(MpiWorld& world, const std::string& config_path, const RunOptions& options);

}  // namespace symx
