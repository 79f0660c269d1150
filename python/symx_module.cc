// The `symx` Python module: the policy, the tasks and runs (docs/python.md).
#include "py_common.h"
#include "symx/common/cpu_isa.h"
#include "symx/common/paths.h"
#include "symx/common/text_util.h"
#include "symx/runtime/model.h"

namespace symx::python {

PYBIND11_MODULE(symx, m) {
  m.doc() = "symx: symmetry exploitation at inference time (docs/python.md)";
  // SYMX_CPU_ISA refused as the CLI refuses it: a typo would otherwise cap nothing
  if (std::string isa_error; !cpu_isa::CapEnvironmentIsKnown(&isa_error)) {
    throw py::import_error("symx: " + OneLine(isa_error));
  }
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
