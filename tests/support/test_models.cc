#include "test_models.h"

#include <torch/script.h>
#include <torch/torch.h>

namespace symx::testing {

void SaveScriptModel(const std::string& path, const std::string& source) {
  torch::jit::Module module("SymxTestModel");
  module.define(source);
  module.save(path);
}

void SaveLinearModel(const std::string& path, const std::vector<float>& value_w, float value_b,
                     const std::vector<float>& act_w, const std::vector<float>& act_b) {
  const int64_t obs_dim = static_cast<int64_t>(value_w.size());
  const int64_t act_dim = static_cast<int64_t>(act_b.size());
  torch::jit::Module module("SymxLinearModel");
  module.register_buffer("value_w", torch::tensor(value_w).reshape({obs_dim, 1}));
  module.register_buffer("value_b", torch::tensor({value_b}));
  module.register_buffer("act_w", torch::tensor(act_w).reshape({act_dim, obs_dim}));
  module.register_buffer("act_b", torch::tensor(act_b));
  module.define(R"(
def value(self, obs):
    return (torch.matmul(obs, self.value_w) + self.value_b).squeeze(-1)

def act(self, obs):
    return torch.addmm(self.act_b, obs, self.act_w.t())
)");
  module.save(path);
}

void SaveRandomMlpModel(const std::string& path, uint64_t seed) {
  torch::manual_seed(seed);
  torch::jit::Module module("SymxRandomMlp");
  auto add = [&](const std::string& name, std::vector<int64_t> shape, double scale) {
    module.register_buffer(name, torch::randn(shape) * scale);
  };
  add("a_w1", {64, 15}, 0.3);
  add("a_b1", {64}, 0.0);
  add("a_w2", {64, 64}, 0.15);
  add("a_b2", {64}, 0.0);
  add("a_w3", {6, 64}, 0.1);
  add("a_b3", {6}, 0.0);
  add("c_w1", {64, 15}, 0.3);
  add("c_b1", {64}, 0.0);
  add("c_w2", {64, 64}, 0.15);
  add("c_b2", {64}, 0.0);
  add("c_w3", {1, 64}, 0.1);
  add("c_b3", {1}, 0.0);
  module.register_buffer("obs_mean", torch::zeros({15}));
  module.register_buffer("obs_var", torch::ones({15}));
  module.define(R"(
def normalize(self, obs):
    return torch.clamp((obs - self.obs_mean) / torch.sqrt(self.obs_var + 1e-8), -10.0, 10.0)

def value(self, obs):
    x = self.normalize(obs)
    h = torch.tanh(torch.addmm(self.c_b1, x, self.c_w1.t()))
    h = torch.tanh(torch.addmm(self.c_b2, h, self.c_w2.t()))
    return torch.addmm(self.c_b3, h, self.c_w3.t()).squeeze(-1)

def act(self, obs):
    x = self.normalize(obs)
    h = torch.tanh(torch.addmm(self.a_b1, x, self.a_w1.t()))
    h = torch.tanh(torch.addmm(self.a_b2, h, self.a_w2.t()))
    return torch.addmm(self.a_b3, h, self.a_w3.t())
)");
  module.save(path);
}

void SaveExportLikeModel(const std::string& path, uint64_t seed, const std::string& activation, int hidden,
                         bool normalize) {
  // the buffers and attributes in the trainer's order (models/src/a2c_export.cc), so that
  // with tanh LibTorch prints the trainer's code for it, byte for byte
  torch::manual_seed(seed);
  torch::jit::Module module("SymxActorCritic");
  module.register_buffer("obs_mean", torch::randn({15}, torch::kDouble) * 0.2);
  module.register_buffer("obs_var", torch::rand({15}, torch::kDouble) + 0.05);
  for (const std::string p : {"pi", "vf"}) {
    const int64_t out = p == "pi" ? 6 : 1;
    module.register_buffer(p + "_w1", torch::randn({15, hidden}) * 0.3);
    module.register_buffer(p + "_b1", torch::randn({hidden}) * 0.1);
    module.register_buffer(p + "_w2", torch::randn({hidden, hidden}) * 0.15);
    module.register_buffer(p + "_b2", torch::randn({hidden}) * 0.1);
    module.register_buffer(p + "_w3", torch::randn({hidden, out}) * 0.1);
    module.register_buffer(p + "_b3", torch::randn({out}) * 0.1);
    if (p == "pi") module.register_buffer("log_std", torch::zeros({6}));
  }
  module.register_attribute("normalize_obs", c10::BoolType::get(), normalize);
  module.register_attribute("clip_obs", c10::FloatType::get(), 10.0);
  module.register_attribute("epsilon", c10::FloatType::get(), 1e-8);
  std::string script = R"(
def normalize(self, obs: Tensor) -> Tensor:
    if self.normalize_obs:
        z = (obs.double() - self.obs_mean) / torch.sqrt(self.obs_var + self.epsilon)
        return torch.clamp(z, -self.clip_obs, self.clip_obs).float()
    return obs.float()

def value(self, obs: Tensor) -> Tensor:
    x = self.normalize(obs)
    h = torch.ACT(torch.addmm(self.vf_b1, x, self.vf_w1))
    h = torch.ACT(torch.addmm(self.vf_b2, h, self.vf_w2))
    return torch.addmm(self.vf_b3, h, self.vf_w3).squeeze(1)

def act(self, obs: Tensor) -> Tensor:
    x = self.normalize(obs)
    h = torch.ACT(torch.addmm(self.pi_b1, x, self.pi_w1))
    h = torch.ACT(torch.addmm(self.pi_b2, h, self.pi_w2))
    return torch.addmm(self.pi_b3, h, self.pi_w3)

def forward(self, obs: Tensor) -> Tensor:
    return self.act(obs)
)";
  for (std::size_t at; (at = script.find("ACT")) != std::string::npos;) script.replace(at, 3, activation);
  module.define(script);
  module.save(path);
}

}  // namespace symx::testing
