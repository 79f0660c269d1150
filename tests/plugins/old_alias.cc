// A plugin as the SDK before the C entry function built it: the entry is a
// Boost.DLL alias, a data symbol holding a pointer. The host must refuse it
// with a message, never call it.
#include <boost/dll/alias.hpp>

// (not plugin_abi.h: it declares symx_plugin_entry as the function it now is)
struct symx_plugin;

namespace {
const symx_plugin* Descriptor() { return nullptr; }
}  // namespace

BOOST_DLL_ALIAS(Descriptor, symx_plugin_entry)
