// A shared library with no symx entry point.
#include "symx/plugin_abi.h"

extern "C" __attribute__((visibility("default"))) int symx_something_else() { return 42; }
