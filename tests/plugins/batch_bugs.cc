// The paper's reflection (negate obs 1, 4, 7, 9 and action 0) with a batch
// bug, for `symx verify`'s batch consistency check: every single-row call is
// right, so only a batched call shows it. bug (required):
//   row0      transform_obs reflects row 0 into every row (ignores the row offset)
//   first_row transform_action writes only the first row of its output
//   nan_row   transform_obs writes NaN into the middle row of a batch of 2 rows or more
#include <cmath>
#include <limits>
#include <string>

#include "symx/plugin_sdk.h"

class BatchBugs {
 public:
  static constexpr const char* kName = "batch_bugs";
  static constexpr const char* kDescription = "the reflection with a batch bug (a test plugin)";
  static constexpr const char* kParams[] = {"bug", nullptr};

  BatchBugs(const symx::sdk::Params& params, int, int) : bug_(params.GetString("bug", "")) {
    if (bug_ != "row0" && bug_ != "first_row" && bug_ != "nan_row") {
      throw symx::sdk::ParamError("parameter 'bug': expected row0, first_row or nan_row");
    }
  }
  void TransformObs(const float* obs, float* out, int64_t rows, int dim) const {
    for (int64_t r = 0; r < rows; ++r) {
      const float* o = obs + (bug_ == "row0" ? 0 : r * dim);
      for (int i = 0; i < dim; ++i) out[r * dim + i] = (i == 1 || i == 4 || i == 7 || i == 9) ? -o[i] : o[i];
    }
    if (bug_ == "nan_row" && rows > 1) out[(rows / 2) * dim] = std::numeric_limits<float>::quiet_NaN();
  }
  void TransformAction(const float*, const float* action, float* out, int64_t rows, int, int act_dim) const {
    const int64_t written = bug_ == "first_row" ? 1 : rows;
    for (int64_t r = 0; r < written; ++r) {
      for (int i = 0; i < act_dim; ++i) out[r * act_dim + i] = i == 0 ? -action[r * act_dim] : action[r * act_dim + i];
    }
  }

 private:
  std::string bug_;
};

SYMX_PLUGIN(BatchBugs)
