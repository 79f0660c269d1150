/* A symmetry plugin written in plain C from plugin_abi.h alone: the
 * reflection y -> -y (negates observations 1, 4, 7, 9 and action 0 unless
 * the parameters obs_negate / action_negate say otherwise). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "symx/plugin_abi.h"

#define MAX_DIM 64

typedef struct mirror {
  int obs[MAX_DIM], n_obs;
  int act[MAX_DIM], n_act;
} mirror;

/* parses "1 4 7" into out (each index in [0, dim), none repeated) */
static int parse_indices(const char* key, const char* text, int dim, int* out, int* n, char* error,
                         size_t error_size) {
  char seen[MAX_DIM] = {0};
  const char* p = text;
  *n = 0;
  for (;;) {
    while (*p == ' ') ++p;
    if (*p == '\0') return SYMX_OK;
    char* end = NULL;
    errno = 0;
    long v = strtol(p, &end, 10);
    if (end == p || errno != 0 || (*end != ' ' && *end != '\0')) {
      snprintf(error, error_size, "parameter '%s': expected a list of integers, got '%s'", key, text);
      return SYMX_ERROR;
    }
    if (v < 0 || v >= dim || dim > MAX_DIM) {
      snprintf(error, error_size, "parameter '%s': index %ld is out of range for dimension %d", key, v, dim);
      return SYMX_ERROR;
    }
    if (seen[v]) {
      snprintf(error, error_size, "parameter '%s': index %ld repeats", key, v);
      return SYMX_ERROR;
    }
    seen[v] = 1;
    out[(*n)++] = (int)v;
    p = end;
  }
}

static int create(const symx_param* params, int32_t n_params, int32_t obs_dim, int32_t act_dim,
                  void** instance, char* error, size_t error_size) {
  const char* obs_text = "1 4 7 9";
  const char* act_text = "0";
  for (int32_t i = 0; i < n_params; ++i) {
    if (strcmp(params[i].key, "obs_negate") == 0) obs_text = params[i].value;
    if (strcmp(params[i].key, "action_negate") == 0) act_text = params[i].value;
  }
  mirror* m = calloc(1, sizeof(mirror));
  if (m == NULL) {
    snprintf(error, error_size, "out of memory");
    return SYMX_ERROR;
  }
  if (parse_indices("obs_negate", obs_text, obs_dim, m->obs, &m->n_obs, error, error_size) != SYMX_OK ||
      parse_indices("action_negate", act_text, act_dim, m->act, &m->n_act, error, error_size) != SYMX_OK) {
    free(m);
    return SYMX_ERROR;
  }
  *instance = m;
  return SYMX_OK;
}

static void destroy(void* instance) { free(instance); }

static void negate(const int* indices, int n, const float* in, float* out, int64_t rows, int32_t dim) {
  memcpy(out, in, (size_t)(rows * dim) * sizeof(float));
  for (int64_t r = 0; r < rows; ++r) {
    for (int i = 0; i < n; ++i) out[r * dim + indices[i]] = -in[r * dim + indices[i]];
  }
}

static int transform_obs(void* instance, const float* obs, float* out, int64_t rows, int32_t obs_dim,
                         char* error, size_t error_size) {
  (void)error;
  (void)error_size;
  const mirror* m = instance;
  negate(m->obs, m->n_obs, obs, out, rows, obs_dim);
  return SYMX_OK;
}

static int transform_action(void* instance, const float* obs, const float* action, float* out, int64_t rows,
                            int32_t obs_dim, int32_t act_dim, char* error, size_t error_size) {
  (void)obs;
  (void)obs_dim;
  (void)error;
  (void)error_size;
  const mirror* m = instance;
  negate(m->act, m->n_act, action, out, rows, act_dim);
  return SYMX_OK;
}

static const char* const kParams[] = {"obs_negate", "action_negate", NULL};

static const symx_plugin kDescriptor = {
    SYMX_PLUGIN_ABI_VERSION, sizeof(symx_plugin), "mirror_c", "y -> -y, written in C (a test plugin)",
    kParams, SYMX_PLUGIN_INVOLUTION, 0, 0, create, destroy, transform_obs, transform_action, NULL};

const symx_plugin* symx_plugin_entry(void) { return &kDescriptor; }
