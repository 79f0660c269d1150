// Real TorchScript files for the runtime's tests and benchmarks, made in C++
// (torch::jit::Module::define), so no Python is needed. LibTorch stays out of
// this header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace symx::testing {

// A module whose methods are the given TorchScript source (it may define
// value, act, both or neither, and use only `obs`).
void SaveScriptModel(const std::string& path, const std::string& source);

// value(obs) = obs @ value_w + value_b; act(obs) = obs @ act_w^T + act_b.
// value_w has obs_dim entries, act_w act_dim x obs_dim (row-major).
void SaveLinearModel(const std::string& path, const std::vector<float>& value_w, float value_b,
                     const std::vector<float>& act_w, const std::vector<float>& act_b);

// A random actor-critic with the trained models' shape (15-64-64 tanh, separate
// actor and critic, observation normalisation inside): realistic cost.
void SaveRandomMlpModel(const std::string& path, uint64_t seed);

// A module with the buffers and attributes of symx's trainer export
// (models/src/a2c_export.cc) and random weights, whose hidden layers use
// `activation` ("tanh" as the trainer's; anything else makes a module that
// only looks like one), `hidden` units wide.
void SaveExportLikeModel(const std::string& path, uint64_t seed, const std::string& activation, int hidden = 64,
                         bool normalize = true);

}  // namespace symx::testing
