#include "native_mlp.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "symx/common/native_kernels.h"
#include "trainer_export.h"

namespace symx {
namespace {

// rows copies of the bias: addmm's result starts as its broadcast `self`
// (a plain loop, which the compiler vectorises: a memcpy per row of 64 floats cost more than the copy)
void FillRows(float* dst, const std::vector<float>& bias, int64_t rows) {
  const int64_t cols = static_cast<int64_t>(bias.size());
  const float* b = bias.data();
  for (int64_t r = 0; r < rows; ++r, dst += cols) {
    for (int64_t c = 0; c < cols; ++c) dst[c] = b[c];
  }
}

// A buffer of the export with this dtype and shape, copied out.
template <typename T>
bool Buffer(const TrainerExport& m, const std::string& name, std::vector<int64_t> shape, std::vector<T>* out,
            std::string* why) {
  const auto it = m.buffers.find(name);
  if (it == m.buffers.end()) {
    *why = "no tensor '" + name + "'";
    return false;
  }
  if (it->second.dtype != (std::is_same_v<T, double> ? 'd' : 'f') || it->second.shape != shape) {
    *why = "'" + name + "' has another dtype or shape";
    return false;
  }
  out->assign(it->second.values.begin(), it->second.values.end());
  return true;
}

bool Stack(const TrainerExport& m, const std::string& p, int in, int out, NativeLayerStack* net, std::string* why) {
  const auto w1 = m.buffers.find(p + "_w1");
  if (w1 == m.buffers.end() || w1->second.shape.size() != 2) {
    *why = "no 2-d tensor '" + p + "_w1'";
    return false;
  }
  const int64_t width = w1->second.shape[1];
  if (width < 1 || width > (1 << 20)) {  // BLAS refuses a zero leading dimension (LibTorch skips the call)
    *why = "'" + p + "_w1' has " + std::to_string(width) + " columns";
    return false;
  }
  const int h = static_cast<int>(width);
  net->in = in;
  net->hidden = h;
  net->out = out;
  return Buffer(m, p + "_w1", {in, h}, &net->w1, why) && Buffer(m, p + "_b1", {h}, &net->b1, why) &&
         Buffer(m, p + "_w2", {h, h}, &net->w2, why) && Buffer(m, p + "_b2", {h}, &net->b2, why) &&
         Buffer(m, p + "_w3", {h, out}, &net->w3, why) && Buffer(m, p + "_b3", {out}, &net->b3, why);
}

}  // namespace

std::unique_ptr<NativeActorCritic> NativeActorCritic::FromExport(const TrainerExport& m, int obs_dim, int act_dim,
                                                                 bool fast_tanh, std::string* why) {
  if (!native_kernels::Missing().empty()) {
    *why = native_kernels::Missing();
    return nullptr;
  }
  std::unique_ptr<NativeActorCritic> n(new NativeActorCritic());
  n->obs_dim_ = obs_dim;
  n->fast_tanh_ = fast_tanh;
  std::vector<double> var;
  if (!Buffer(m, "obs_mean", {obs_dim}, &n->mean_, why) || !Buffer(m, "obs_var", {obs_dim}, &var, why) ||
      !Stack(m, "pi", obs_dim, act_dim, &n->actor_, why) || !Stack(m, "vf", obs_dim, 1, &n->critic_, why)) {
    return nullptr;
  }
  n->normalize_ = m.normalize_obs;
  n->clip_ = m.clip_obs;
  n->scale_.resize(obs_dim);
  for (int j = 0; j < obs_dim; ++j) n->scale_[j] = std::sqrt(var[j] + m.epsilon);  // torch.sqrt(var + eps)
  return n;
}

void NativeActorCritic::Forward(const NativeLayerStack& net, const float* obs, int64_t rows, float* out) const {
  thread_local std::vector<float> x, h1, h2;
  const std::size_t n_in = static_cast<std::size_t>(rows) * obs_dim_;
  x.resize(n_in);
  if (normalize_) {
    // (obs.double() - mean) / sqrt(var + eps), clamped (std::min(std::max(z, lo), hi), NaN kept), then
    // .float(); written with selects so that the compiler vectorises it
    const double* mean = mean_.data();
    const double* scale = scale_.data();
    const double lo = -clip_, hi = clip_;
    float* xr = x.data();
    for (int64_t r = 0; r < rows; ++r, obs += obs_dim_, xr += obs_dim_) {
      for (int j = 0; j < obs_dim_; ++j) {
        const double z = (static_cast<double>(obs[j]) - mean[j]) / scale[j];
        xr[j] = static_cast<float>(z != z ? z : (z < lo ? lo : (hi < z ? hi : z)));
      }
    }
  } else {
    std::memcpy(x.data(), obs, n_in * sizeof(float));
  }
  namespace nk = native_kernels;
  h1.resize(static_cast<std::size_t>(rows) * net.hidden);
  h2.resize(h1.size());
  // addmm(b, x, W) with W [in, out]: the result starts as the bias's rows
  auto layer = [rows](const nk::Matrix& in, const std::vector<float>& w, const std::vector<float>& b, float* out) {
    const int64_t cols = static_cast<int64_t>(b.size());
    FillRows(out, b, rows);
    if (!nk::AtenGemm(in, nk::Contiguous(const_cast<float*>(w.data()), in.cols, cols), 1.0f,
                      nk::Contiguous(out, rows, cols))) {
      throw std::logic_error("native MLP: a layer beyond BLAS's int sizes");
    }
  };
  const auto tanh = fast_tanh_ ? nk::FastTanh : nk::Tanh;
  layer(nk::Contiguous(x.data(), rows, obs_dim_), net.w1, net.b1, h1.data());
  tanh(h1.data(), static_cast<int64_t>(h1.size()));
  layer(nk::Contiguous(h1.data(), rows, net.hidden), net.w2, net.b2, h2.data());
  tanh(h2.data(), static_cast<int64_t>(h2.size()));
  layer(nk::Contiguous(h2.data(), rows, net.hidden), net.w3, net.b3, out);
}

void NativeActorCritic::Value(const float* obs, int64_t rows, float* values) const {
  Forward(critic_, obs, rows, values);
}

void NativeActorCritic::Act(const float* obs, int64_t rows, float* actions) const {
  Forward(actor_, obs, rows, actions);
}

}  // namespace symx
