// The `symx` Python module: the policy, the tasks and runs (docs/python.md).
#include "py_common.h"
#include "symx/common/paths.h"
#include "symx/runtime/model.h"

namespace symx::python {

PYBIND11_MODULE(symx, m) {
  m.doc() = "symx: symmetry exploitation at inference time (docs/python.md)";
  // the runtime finds its plugin probe, server, plugins and scripts beside the module's tree
  const std::string bin = ModuleBinDir();
  if (!bin.empty()) SetExecutableDir(bin);
  // as symx run: LibTorch and OpenBLAS on the calling thread (the same numbers as the CLI)
  UseSingleThreadedTorch();
  RegisterErrors(m);
  RegisterPolicy(m);
  RegisterEnv(m);
  RegisterRun(m);
  m.attr("__version__") = SYMX_VERSION;
}

}  // namespace symx::python
