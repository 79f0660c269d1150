/* A plugin whose messages misbehave, as the parameter `error` says: "fill"
 * fills the whole error buffer with 'x' and no terminating NUL, "newlines"
 * writes a message with newlines and control characters; create fails that
 * way. With "fill_later" / "newlines_later" create succeeds and the
 * transforms fail that way. Its description has a newline and an escape
 * sequence too. */
#include <stdio.h>
#include <string.h>

#include "symx/plugin_abi.h"

static int mode_fill = 0;

static int fail(char* error, size_t error_size) {
  if (mode_fill) {
    memset(error, 'x', error_size); /* no NUL anywhere */
  } else {
    snprintf(error, error_size, "first line\nsecond line\r\n\x1b[31mthird\tline\a");
  }
  return SYMX_ERROR;
}

static int create(const symx_param* params, int32_t n_params, int32_t obs_dim, int32_t act_dim,
                  void** instance, char* error, size_t error_size) {
  (void)obs_dim;
  (void)act_dim;
  static int dummy;
  for (int32_t i = 0; i < n_params; ++i) {
    if (strcmp(params[i].key, "error") == 0) {
      mode_fill = strncmp(params[i].value, "fill", 4) == 0;
      if (strstr(params[i].value, "_later") == NULL) return fail(error, error_size);
    }
  }
  *instance = &dummy;
  return SYMX_OK;
}

static void destroy(void* instance) { (void)instance; }

static int transform_obs(void* instance, const float* obs, float* out, int64_t rows, int32_t obs_dim,
                         char* error, size_t error_size) {
  (void)instance;
  (void)obs;
  (void)out;
  (void)rows;
  (void)obs_dim;
  return fail(error, error_size);
}

static int transform_action(void* instance, const float* obs, const float* action, float* out, int64_t rows,
                            int32_t obs_dim, int32_t act_dim, char* error, size_t error_size) {
  (void)instance;
  (void)obs;
  (void)action;
  (void)out;
  (void)rows;
  (void)obs_dim;
  (void)act_dim;
  return fail(error, error_size);
}

static const char* const kParams[] = {"error", NULL};

static const symx_plugin kDescriptor = {
    SYMX_PLUGIN_ABI_VERSION, sizeof(symx_plugin), "rude", "a description\nover two lines\x1b[2J",
    kParams, 0, 0, 0, create, destroy, transform_obs, transform_action, NULL};

const symx_plugin* symx_plugin_entry(void) { return &kDescriptor; }
