#include "native_mlp.h"

#include <dlfcn.h>
#include <immintrin.h>
#include <torch/script.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace symx {
namespace {

// Fortran BLAS, as LibTorch calls it (ATen's cpublas::gemm -> sgemm_)
using Sgemm = void (*)(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                       const float* beta, float* c, const int* ldc);
using Tanh16 = __m512 (*)(__m512);
using Tanh8 = __m256 (*)(__m256);

// A symbol of the libraries LibTorch itself was linked with: from the global
// scope, or (in a library loaded RTLD_LOCAL, as Python loads extensions) from
// the already loaded library by name; never a library of its own.
void* Symbol(const char* name, const char* library) {
  if (void* sym = ::dlsym(RTLD_DEFAULT, name)) return sym;
  void* handle = ::dlopen(library, RTLD_NOW | RTLD_NOLOAD);
  if (handle == nullptr) return nullptr;
  void* sym = ::dlsym(handle, name);
  ::dlclose(handle);  // NOLOAD took a reference; the library stays, LibTorch holds it
  return sym;
}

// The entry points LibTorch itself was linked with, found in this process.
struct Kernels {
  Sgemm sgemm = nullptr;
  Tanh16 tanh16 = nullptr;  // AVX-512 build of Sleef's 1-ulp tanh, where the CPU has AVX-512
  Tanh8 tanh8 = nullptr;    // else its AVX2 build (the one LibTorch 1.13 calls)
  std::string missing;
};

const Kernels& GetKernels() {
  static const Kernels k = [] {
    Kernels out;
    out.sgemm = reinterpret_cast<Sgemm>(Symbol("sgemm_", "libblas.so.3"));
    if (__builtin_cpu_supports("avx512f")) {
      out.tanh16 = reinterpret_cast<Tanh16>(Symbol("Sleef_tanhf16_u10avx512f", "libsleef.so.3"));
    }
    if (out.tanh16 == nullptr && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
      out.tanh8 = reinterpret_cast<Tanh8>(Symbol("Sleef_tanhf8_u10avx2", "libsleef.so.3"));
    }
    if (out.sgemm == nullptr) out.missing = "no BLAS sgemm_ in this process";
    if (out.tanh16 == nullptr && out.tanh8 == nullptr) out.missing = "no Sleef AVX2 or AVX-512 tanh in this process";
    return out;
  }();
  return k;
}

// In place; a short tail goes through the same vector function, zero-padded
// (as ATen's vml map does).
__attribute__((target("avx512f"))) void Tanh512(Tanh16 f, float* x, int64_t n) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) _mm512_storeu_ps(x + i, f(_mm512_loadu_ps(x + i)));
  if (i < n) {
    alignas(64) float tail[16] = {};
    std::memcpy(tail, x + i, (n - i) * sizeof(float));
    _mm512_store_ps(tail, f(_mm512_load_ps(tail)));
    std::memcpy(x + i, tail, (n - i) * sizeof(float));
  }
}

__attribute__((target("avx2,fma"))) void Tanh256(Tanh8 f, float* x, int64_t n) {
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(x + i, f(_mm256_loadu_ps(x + i)));
  if (i < n) {
    alignas(32) float tail[8] = {};
    std::memcpy(tail, x + i, (n - i) * sizeof(float));
    _mm256_store_ps(tail, f(_mm256_load_ps(tail)));
    std::memcpy(x + i, tail, (n - i) * sizeof(float));
  }
}

void Tanh(float* x, int64_t n) {
  const Kernels& k = GetKernels();
  if (k.tanh16 != nullptr) {
    Tanh512(k.tanh16, x, n);
  } else {
    Tanh256(k.tanh8, x, n);
  }
}

// rows copies of the bias: addmm's result starts as its broadcast `self`
void FillRows(float* dst, const std::vector<float>& bias, int64_t rows) {
  const std::size_t cols = bias.size();
  for (int64_t r = 0; r < rows; ++r) std::memcpy(dst + r * cols, bias.data(), cols * sizeof(float));
}

// A tensor attribute of the module: its dtype and shape, copied out.
template <typename T>
bool Buffer(const torch::jit::Module& m, const char* name, std::vector<int64_t> shape, std::vector<T>* out,
            std::string* why) {
  if (!m.hasattr(name) || !m.attr(name).isTensor()) {
    *why = std::string("no tensor '") + name + "'";
    return false;
  }
  const at::Tensor t = m.attr(name).toTensor();
  const auto dtype = std::is_same_v<T, double> ? at::kDouble : at::kFloat;
  if (t.scalar_type() != dtype || t.sizes().vec() != shape || t.device().type() != at::kCPU) {
    *why = std::string("'") + name + "' has another dtype or shape";
    return false;
  }
  const at::Tensor c = t.contiguous();
  out->assign(c.data_ptr<T>(), c.data_ptr<T>() + c.numel());
  return true;
}

bool Stack(const torch::jit::Module& m, const std::string& p, int in, int out, NativeLayerStack* net,
           std::string* why) {
  if (!m.hasattr(p + "_w1") || !m.attr(p + "_w1").isTensor() || m.attr(p + "_w1").toTensor().dim() != 2) {
    *why = "no 2-d tensor '" + p + "_w1'";
    return false;
  }
  const int64_t width = m.attr(p + "_w1").toTensor().size(1);
  if (width < 1 || width > (1 << 20)) {  // BLAS refuses a zero leading dimension (LibTorch skips the call)
    *why = "'" + p + "_w1' has " + std::to_string(width) + " columns";
    return false;
  }
  const int h = static_cast<int>(width);
  net->in = in;
  net->hidden = h;
  net->out = out;
  return Buffer(m, (p + "_w1").c_str(), {in, h}, &net->w1, why) && Buffer(m, (p + "_b1").c_str(), {h}, &net->b1, why) &&
         Buffer(m, (p + "_w2").c_str(), {h, h}, &net->w2, why) && Buffer(m, (p + "_b2").c_str(), {h}, &net->b2, why) &&
         Buffer(m, (p + "_w3").c_str(), {h, out}, &net->w3, why) && Buffer(m, (p + "_b3").c_str(), {out}, &net->b3, why);
}

}  // namespace

std::unique_ptr<NativeActorCritic> NativeActorCritic::FromModule(const torch::jit::Module& m, int obs_dim,
                                                                 int act_dim, std::string* why) {
  const Kernels& k = GetKernels();
  if (!k.missing.empty()) {
    *why = k.missing;
    return nullptr;
  }
  std::unique_ptr<NativeActorCritic> n(new NativeActorCritic());
  n->obs_dim_ = obs_dim;
  std::vector<double> var;
  if (!Buffer(m, "obs_mean", {obs_dim}, &n->mean_, why) || !Buffer(m, "obs_var", {obs_dim}, &var, why) ||
      !Stack(m, "pi", obs_dim, act_dim, &n->actor_, why) || !Stack(m, "vf", obs_dim, 1, &n->critic_, why)) {
    return nullptr;
  }
  for (const char* name : {"normalize_obs", "clip_obs", "epsilon"}) {
    if (!m.hasattr(name)) {
      *why = std::string("no attribute '") + name + "'";
      return nullptr;
    }
  }
  const c10::IValue normalize = m.attr("normalize_obs"), clip = m.attr("clip_obs"), eps = m.attr("epsilon");
  if (!normalize.isBool() || !clip.isDouble() || !eps.isDouble()) {
    *why = "normalize_obs, clip_obs or epsilon has another type";
    return nullptr;
  }
  n->normalize_ = normalize.toBool();
  n->clip_ = clip.toDouble();
  n->scale_.resize(obs_dim);
  for (int j = 0; j < obs_dim; ++j) n->scale_[j] = std::sqrt(var[j] + eps.toDouble());  // torch.sqrt(var + eps)
  return n;
}

void NativeActorCritic::Forward(const NativeLayerStack& net, const float* obs, int64_t rows, float* out) const {
  thread_local std::vector<float> x, h1, h2;
  const std::size_t n_in = static_cast<std::size_t>(rows) * obs_dim_;
  x.resize(n_in);
  if (normalize_) {
    // (obs.double() - mean) / sqrt(var + eps), clamped, then .float()
    for (int64_t r = 0; r < rows; ++r) {
      for (int j = 0; j < obs_dim_; ++j) {
        const double z = (static_cast<double>(obs[r * obs_dim_ + j]) - mean_[j]) / scale_[j];
        x[r * obs_dim_ + j] = static_cast<float>(std::isnan(z) ? z : std::min(std::max(z, -clip_), clip_));
      }
    }
  } else {
    std::memcpy(x.data(), obs, n_in * sizeof(float));
  }
  const int m = static_cast<int>(rows), in = net.in, h = net.hidden, o = net.out, one_i = 1;
  const float one = 1.0f;
  const Sgemm sgemm = GetKernels().sgemm;
  h1.resize(static_cast<std::size_t>(rows) * h);
  h2.resize(h1.size());
  // addmm(b, x, W) with W [in, out]: ATen computes C^T = W^T x^T in column-major terms
  FillRows(h1.data(), net.b1, rows);
  sgemm("N", "N", &h, &m, &in, &one, net.w1.data(), &h, x.data(), &in, &one, h1.data(), &h);
  Tanh(h1.data(), static_cast<int64_t>(h1.size()));
  FillRows(h2.data(), net.b2, rows);
  sgemm("N", "N", &h, &m, &h, &one, net.w2.data(), &h, h1.data(), &h, &one, h2.data(), &h);
  Tanh(h2.data(), static_cast<int64_t>(h2.size()));
  FillRows(out, net.b3, rows);
  if (o == 1) {
    // a [rows, 1] result is column-major already: ATen transposes both operands instead
    sgemm("T", "T", &m, &one_i, &h, &one, h2.data(), &h, net.w3.data(), &one_i, &one, out, &m);
  } else {
    sgemm("N", "N", &o, &m, &h, &one, net.w3.data(), &o, h2.data(), &h, &one, out, &o);
  }
}

void NativeActorCritic::Value(const float* obs, int64_t rows, float* values) const {
  Forward(critic_, obs, rows, values);
}

void NativeActorCritic::Act(const float* obs, int64_t rows, float* actions) const {
  Forward(actor_, obs, rows, actions);
}

}  // namespace symx
