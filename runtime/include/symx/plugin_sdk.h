// symx plugin SDK: write a symmetry as an ordinary C++ class, export it with
// one macro. The helper turns the class into the C descriptor of
// plugin_abi.h and catches every exception, reporting it through the error
// buffer, so nothing C++ crosses the library boundary.
//
//   class MirrorY {
//    public:
//     static constexpr const char* kName = "mirror_y";        // = YAML `library:`
//     static constexpr const char* kDescription = "negates y";
//     static constexpr const char* kParams[] = {"indices", nullptr};
//     static constexpr uint32_t kFlags = SYMX_PLUGIN_INVOLUTION;   // optional
//     MirrorY(const symx::sdk::Params& params, int obs_dim, int act_dim);  // may throw
//     void TransformObs(const float* obs, float* out, int64_t rows, int obs_dim) const;
//     void TransformAction(const float* obs, const float* action, float* out, int64_t rows,
//                          int obs_dim, int act_dim) const;
//   };
//   SYMX_PLUGIN(MirrorY)
//
// A transform whose effect depends on the state (like rotating by -q1) also
// defines TransformObsWith(reference, obs, out, rows, obs_dim): the transform
// chosen for `reference` applied to `obs` (symx verify needs it).
//
// Build it with symx_add_plugin(mirror_y SOURCES mirror_y.cpp) (CMake).
#ifndef SYMX_PLUGIN_SDK_H_
#define SYMX_PLUGIN_SDK_H_

#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "symx/plugin_abi.h"

namespace symx {
namespace sdk {

// Thrown by a plugin for a bad parameter; the message reaches the user.
class ParamError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The parameters given in YAML, as text, with typed getters.
class Params {
 public:
  Params() = default;
  Params(const symx_param* params, int32_t n) {
    for (int32_t i = 0; i < n; ++i) values_[params[i].key] = params[i].value;
  }
  bool Has(const std::string& key) const { return values_.count(key) != 0; }
  std::string GetString(const std::string& key, const std::string& fallback) const {
    auto it = values_.find(key);
    return it == values_.end() ? fallback : it->second;
  }
  double GetDouble(const std::string& key, double fallback) const {
    if (!Has(key)) return fallback;
    const std::vector<double> v = Parse<double>(key, "a number");
    if (v.size() != 1) throw ParamError("parameter '" + key + "': expected one number");
    return v[0];
  }
  int GetInt(const std::string& key, int fallback) const {
    if (!Has(key)) return fallback;
    const std::vector<int> v = Parse<int>(key, "an integer");
    if (v.size() != 1) throw ParamError("parameter '" + key + "': expected one integer");
    return v[0];
  }
  std::vector<int> GetInts(const std::string& key, std::vector<int> fallback) const {
    return Has(key) ? Parse<int>(key, "a list of integers") : fallback;
  }
  std::vector<double> GetDoubles(const std::string& key, std::vector<double> fallback) const {
    return Has(key) ? Parse<double>(key, "a list of numbers") : fallback;
  }
  // Parameters a plugin cannot do without (a task's layout: plugins have no
  // default indices; a task's preset supplies them): ParamError if absent.
  int RequireInt(const std::string& key) const {
    Require(key, "an integer");
    return GetInt(key, 0);
  }
  std::vector<int> RequireInts(const std::string& key) const {
    Require(key, "a list of integers");
    return Parse<int>(key, "a list of integers");
  }
  bool GetBool(const std::string& key, bool fallback) const {
    if (!Has(key)) return fallback;
    const std::string v = values_.at(key);
    if (v == "true") return true;
    if (v == "false") return false;
    throw ParamError("parameter '" + key + "': expected true or false, got '" + v + "'");
  }

 private:
  void Require(const std::string& key, const char* expected) const {
    if (!Has(key)) {
      throw ParamError("parameter '" + key + "' is required (" + expected +
                       "); give it in params, or use a preset of the task (`symx tasks` lists them)");
    }
  }
  template <typename T>
  std::vector<T> Parse(const std::string& key, const char* expected) const {
    const std::string& text = values_.at(key);
    std::istringstream in(text);
    std::vector<T> out;
    std::string token;
    while (in >> token) {
      std::istringstream one(token);
      T value{};
      if (!(one >> value) || !one.eof()) {
        throw ParamError("parameter '" + key + "': expected " + expected + ", got '" + text + "'");
      }
      out.push_back(value);
    }
    return out;
  }
  std::map<std::string, std::string> values_;
};

// Checks that every index is in [0, dim) and appears once.
inline void CheckIndices(const std::string& key, const std::vector<int>& indices, int dim) {
  std::vector<bool> seen(dim, false);
  for (int i : indices) {
    if (i < 0 || i >= dim) {
      throw ParamError("parameter '" + key + "': index " + std::to_string(i) +
                       " is out of range for dimension " + std::to_string(dim));
    }
    if (seen[i]) throw ParamError("parameter '" + key + "': index " + std::to_string(i) + " repeats");
    seen[i] = true;
  }
}

namespace detail {

inline void WriteError(char* error, size_t size, const char* message) {
  if (error != nullptr && size > 0) std::snprintf(error, size, "%s", message);
}

template <typename T>
struct Flags {
  template <typename U>
  static constexpr uint32_t Get(decltype(U::kFlags)*) { return U::kFlags; }
  template <typename U>
  static constexpr uint32_t Get(...) { return 0; }
  static constexpr uint32_t value = Get<T>(nullptr);
};

template <typename T>
struct Dims {
  template <typename U>
  static constexpr int32_t Obs(decltype(U::kObsDim)*) { return U::kObsDim; }
  template <typename U>
  static constexpr int32_t Obs(...) { return 0; }
  template <typename U>
  static constexpr int32_t Act(decltype(U::kActDim)*) { return U::kActDim; }
  template <typename U>
  static constexpr int32_t Act(...) { return 0; }
};

// Runs f, turning any exception into SYMX_ERROR and a message.
template <typename F>
int Guard(char* error, size_t size, F&& f) {
  try {
    f();
    return SYMX_OK;
  } catch (const std::exception& e) {
    WriteError(error, size, e.what());
  } catch (...) {
    WriteError(error, size, "unknown exception");
  }
  return SYMX_ERROR;
}

// Whether T has TransformObsWith (state-dependent transforms).
template <typename T, typename = void>
struct HasObsWith : std::false_type {};
template <typename T>
struct HasObsWith<T, std::void_t<decltype(std::declval<const T&>().TransformObsWith(
                         static_cast<const float*>(nullptr), static_cast<const float*>(nullptr),
                         static_cast<float*>(nullptr), int64_t{0}, 0))>> : std::true_type {};

template <typename T>
struct Adapter {
  static int Create(const symx_param* params, int32_t n, int32_t obs_dim, int32_t act_dim,
                    void** instance, char* error, size_t size) {
    return Guard(error, size, [&] { *instance = new T(Params(params, n), obs_dim, act_dim); });
  }
  static void Destroy(void* instance) { delete static_cast<T*>(instance); }
  static int TransformObs(void* instance, const float* obs, float* out, int64_t rows,
                          int32_t obs_dim, char* error, size_t size) {
    return Guard(error, size,
                 [&] { static_cast<const T*>(instance)->TransformObs(obs, out, rows, obs_dim); });
  }
  static int TransformAction(void* instance, const float* obs, const float* action, float* out,
                             int64_t rows, int32_t obs_dim, int32_t act_dim, char* error,
                             size_t size) {
    return Guard(error, size, [&] {
      static_cast<const T*>(instance)->TransformAction(obs, action, out, rows, obs_dim, act_dim);
    });
  }
  static int TransformObsWith(void* instance, const float* reference, const float* obs, float* out,
                              int64_t rows, int32_t obs_dim, char* error, size_t size) {
    if constexpr (HasObsWith<T>::value) {
      return Guard(error, size, [&] {
        static_cast<const T*>(instance)->TransformObsWith(reference, obs, out, rows, obs_dim);
      });
    } else {
      return SYMX_ERROR;  // never called: the descriptor's pointer is NULL
    }
  }
  static const symx_plugin* Descriptor() {
    static const symx_plugin descriptor = {
        SYMX_PLUGIN_ABI_VERSION, sizeof(symx_plugin), T::kName, T::kDescription, T::kParams,
        Flags<T>::value, Dims<T>::template Obs<T>(nullptr), Dims<T>::template Act<T>(nullptr),
        &Create, &Destroy, &TransformObs, &TransformAction,
        HasObsWith<T>::value ? &TransformObsWith : nullptr};
    return &descriptor;
  }
};

}  // namespace detail
}  // namespace sdk
}  // namespace symx

// Exports class T as this library's symx plugin (once per library): defines
// the ABI's entry function, extern "C" with default visibility.
#define SYMX_PLUGIN(T)                                                \
  extern "C" SYMX_PLUGIN_EXPORT const symx_plugin* symx_plugin_entry(void) { \
    return ::symx::sdk::detail::Adapter<T>::Descriptor();             \
  }

#endif  // SYMX_PLUGIN_SDK_H_
