/* symx plugin ABI, version 1: the only thing that crosses between the runtime
 * and a symmetry plugin. Plain C types only: no exceptions, no std:: types, no
 * Eigen, yaml-cpp or torch, so a plugin built with other flags or another
 * compiler still loads. Most authors never touch this header directly: they
 * write a C++ class and export it with SYMX_PLUGIN (plugin_sdk.h).
 *
 * A plugin is a shared library that exports a plain C function
 *   const symx_plugin* symx_plugin_entry(void);
 * (declared below with default visibility, so defining it exports it even
 * under -fvisibility=hidden) returning a pointer to a static symx_plugin.
 * SYMX_PLUGIN defines it for C++ authors; a C plugin defines it itself
 * (tests/plugins/mirror_c.c). A data symbol of that name (the Boost.DLL alias
 * of earlier symx SDKs) is refused with "rebuild the plugin against this SDK".
 *
 * Semantics: transform_obs maps a batch of observations o to o^m;
 * transform_action maps the actions chosen for o^m back to actions for the
 * real states (it also receives o, for state-dependent action maps). All
 * functions must be reentrant: the runtime calls one instance from several threads. */
#ifndef SYMX_PLUGIN_ABI_H_
#define SYMX_PLUGIN_ABI_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SYMX_PLUGIN_ABI_VERSION 1u
#define SYMX_PLUGIN_ENTRY "symx_plugin_entry"

/* return values of create / transform_* */
#define SYMX_OK 0
#define SYMX_ERROR 1

/* flags: properties the plugin claims, which `symx verify` checks */
#define SYMX_PLUGIN_INVOLUTION (1u << 0) /* applying the transform twice is the identity */

typedef struct symx_param {
  const char* key;   /* parameter name as written in YAML */
  const char* value; /* the YAML scalar's text; a list's items joined by single spaces */
} symx_param;

typedef struct symx_plugin {
  uint32_t abi_version;   /* SYMX_PLUGIN_ABI_VERSION the plugin was built against */
  uint32_t struct_size;   /* sizeof(symx_plugin) as the plugin saw it */
  const char* name;       /* must equal the library name the YAML asked for */
  const char* description; /* one line, shown by `symx plugins` */
  const char* const* param_names; /* NULL-terminated list of accepted parameter names */
  uint32_t flags;         /* SYMX_PLUGIN_* bits */
  int32_t obs_dim;        /* observation size it requires, 0 = any */
  int32_t act_dim;        /* action size it requires, 0 = any */

  /* Makes an instance from n_params parameters (only declared names are ever
   * passed) for the given dimensions. On success sets *instance and returns
   * SYMX_OK; otherwise writes a one-line reason to error and returns SYMX_ERROR. */
  int (*create)(const symx_param* params, int32_t n_params, int32_t obs_dim, int32_t act_dim,
                void** instance, char* error, size_t error_size);
  /* Frees an instance made by create. */
  void (*destroy)(void* instance);
  /* out[r] = T(obs[r]) for rows r; arrays are rows x obs_dim, row-major, not aliased. */
  int (*transform_obs)(void* instance, const float* obs, float* out, int64_t rows, int32_t obs_dim,
                       char* error, size_t error_size);
  /* out[r] = the action for the real state obs[r] that corresponds to action[r]
   * chosen for T(obs[r]); action and out are rows x act_dim. */
  int (*transform_action)(void* instance, const float* obs, const float* action, float* out,
                          int64_t rows, int32_t obs_dim, int32_t act_dim, char* error,
                          size_t error_size);
  /* Optional (NULL for transforms that do not depend on the state): out[r] =
   * the transform that T chose for reference[r], applied to obs[r]. For a
   * state-dependent transform (rotation by -q1) this is how `symx verify`
   * checks that the dynamics commute with it: the next state is mapped by the
   * same group element as the current one. transform_obs_with(o, o) must equal
   * transform_obs(o). */
  int (*transform_obs_with)(void* instance, const float* reference, const float* obs, float* out,
                            int64_t rows, int32_t obs_dim, char* error, size_t error_size);
} symx_plugin;

typedef const symx_plugin* (*symx_plugin_entry_fn)(void);

#if defined(__GNUC__)
#define SYMX_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define SYMX_PLUGIN_EXPORT
#endif

/* The entry point every plugin defines (exactly once per library). */
SYMX_PLUGIN_EXPORT const symx_plugin* symx_plugin_entry(void);

#ifdef __cplusplus
}
#endif

#endif /* SYMX_PLUGIN_ABI_H_ */
