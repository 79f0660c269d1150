// The wire format between IsolatedPlugin (host) and symx_plugin_server (child).
// Private to those two files; both are built from this tree, so no versioning.
//
// The child is spawned with exactly these descriptors:
//   0, 1, 2  inherited (a plugin's own prints land where they would in-process)
//   3        control: one end of an AF_UNIX SOCK_SEQPACKET pair (one message per call)
//   4        data: a memfd the host maps too; the host grows it (ftruncate, sealed
//            against shrinking) and says its size in every request
//   5        only with --library-fd: the library file the host opened and checked
// After loading the library the child sends one Reply (the hello: descriptor flags, or
// why it could not load). Then for every Request one Reply. EOF on the socket means:
// destroy the instance and exit 0.
#pragma once

#include <cstddef>
#include <cstdint>

namespace symx::isolation {

constexpr int kSocketFd = 3;
constexpr int kShmFd = 4;
constexpr int kLibraryFd = 5;
constexpr size_t kErrorSize = 512;  // as plugin_loader.cc gives the plugin

enum Op : uint32_t {
  kCreate = 1,           // params in shm from offset 0: key\0value\0 ... n_params times
  kTransformObs = 2,     // in0 = obs, out
  kTransformObsWith = 3, // in0 = reference, in1 = obs, out
  kTransformAction = 4,  // in0 = obs, in1 = action, out
};

struct Request {
  uint32_t op;
  uint32_t n_params;
  int32_t obs_dim;
  int32_t act_dim;
  int64_t rows;
  uint64_t shm_size;  // bytes; the child remaps when this differs from its mapping
  uint64_t in0, in1, out;  // byte offsets into the shared memory
};

enum Status : int32_t {
  kOk = 0,          // SYMX_OK
  kError = 1,       // SYMX_ERROR: message holds the plugin's own text
  kNoInstance = 2,  // create() said OK but returned no instance
  kServerError = 3, // the server refused (cannot load, bad request): message says why
};

struct Reply {
  int32_t status;
  uint32_t flags;            // hello: the descriptor's flags
  uint32_t state_dependent;  // hello: transform_obs_with != NULL
  uint32_t reserved;
  char message[kErrorSize];  // NUL-terminated; only strlen + 1 bytes are sent
};

constexpr size_t kReplyHeader = offsetof(Reply, message);

}  // namespace symx::isolation
