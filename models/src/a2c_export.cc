// A2CEnsemble::Export: one model as a TorchScript module (contract 1:
// value(obs), act(obs) on raw observations, normalisation inside), with the
// weights as buffers (stored [in, out]) and the methods in TorchScript.
#include <c10/core/InferenceMode.h>
#include <torch/script.h>

#include <sstream>
#include <string>

#include "a2c_impl.h"
#include "symx/common/atomic_file.h"

namespace symx {
namespace {

constexpr const char* kScript = R"JIT(
def normalize(self, obs: Tensor) -> Tensor:
    if self.normalize_obs:
        z = (obs.double() - self.obs_mean) / torch.sqrt(self.obs_var + self.epsilon)
        return torch.clamp(z, -self.clip_obs, self.clip_obs).float()
    return obs.float()

def value(self, obs: Tensor) -> Tensor:
    x = self.normalize(obs)
    h = torch.tanh(torch.addmm(self.vf_b1, x, self.vf_w1))
    h = torch.tanh(torch.addmm(self.vf_b2, h, self.vf_w2))
    return torch.addmm(self.vf_b3, h, self.vf_w3).squeeze(1)

def act(self, obs: Tensor) -> Tensor:
    x = self.normalize(obs)
    h = torch.tanh(torch.addmm(self.pi_b1, x, self.pi_w1))
    h = torch.tanh(torch.addmm(self.pi_b2, h, self.pi_w2))
    return torch.addmm(self.pi_b3, h, self.pi_w3)

def forward(self, obs: Tensor) -> Tensor:
    return self.act(obs)
)JIT";

// The numbers of one model, cloned out of the ensemble's [M, P] parameters.
class ModelPieces {
 public:
  ModelPieces(const at::Tensor& params, int model) : row_(params[model]) {}
  // [rows, cols] weights, or [cols] biases when rows == 1
  at::Tensor Piece(int offset, int rows, int cols) const {
    at::Tensor t = row_.narrow(0, offset, static_cast<int64_t>(rows) * cols).clone();
    return rows == 1 ? t.view({cols}) : t.view({rows, cols});
  }

 private:
  at::Tensor row_;
};

void RegisterBuffer(torch::jit::Module& m, const std::string& name, const at::Tensor& t) {
  m.register_buffer(name, at::empty_like(t).copy_(t));
}

// one MLP's three layers as <prefix>_w1.._b3 (weights stored [in, out])
void RegisterMlp(torch::jit::Module& m, const std::string& prefix, const ModelPieces& p, const MlpLayout& net) {
  RegisterBuffer(m, prefix + "_w1", p.Piece(net.w1, net.in, net.hidden));
  RegisterBuffer(m, prefix + "_b1", p.Piece(net.b1, 1, net.hidden));
  RegisterBuffer(m, prefix + "_w2", p.Piece(net.w2, net.hidden, net.hidden));
  RegisterBuffer(m, prefix + "_b2", p.Piece(net.b2, 1, net.hidden));
  RegisterBuffer(m, prefix + "_w3", p.Piece(net.w3, net.hidden, net.out));
  RegisterBuffer(m, prefix + "_b3", p.Piece(net.b3, 1, net.out));
}

}  // namespace

void A2CEnsemble::Export(int model, const std::string& path) const {
  impl_->CheckModel(model);
  const Impl& s = *impl_;
  c10::InferenceMode guard;
  const ModelPieces pieces(s.params, model);
  std::vector<double> stats = ObsStatistics(model);
  const int obs_dim = s.obs_dim;
  at::Tensor mean = at::from_blob(stats.data(), {obs_dim}, at::kDouble).clone();
  at::Tensor var = at::from_blob(stats.data() + obs_dim, {obs_dim}, at::kDouble).clone();
  at::Tensor log_std = pieces.Piece(s.log_std, 1, s.act_dim);
  std::string text;
  {
    // a module built outside InferenceMode, so that it holds ordinary tensors
    c10::InferenceMode off(false);
    torch::jit::Module m("SymxActorCritic");
    RegisterBuffer(m, "obs_mean", mean);
    RegisterBuffer(m, "obs_var", var);
    RegisterMlp(m, "pi", pieces, s.actor);
    RegisterBuffer(m, "log_std", log_std);
    RegisterMlp(m, "vf", pieces, s.critic);
    m.register_attribute("normalize_obs", c10::BoolType::get(), s.hp.normalize_obs);
    m.register_attribute("clip_obs", c10::FloatType::get(), s.hp.clip_obs);
    m.register_attribute("epsilon", c10::FloatType::get(), s.hp.norm_epsilon);
    m.define(kScript);
    std::ostringstream out;
    m.save(out);
    text = out.str();
  }
  WriteFileAtomically(path, text);
}

}  // namespace symx
