#include "trainer_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <memory>
#include <utility>

namespace symx {
namespace {

// code/__torch__.py of every model symx's trainer exports with LibTorch 1.13
// (the shipped models/exp1, models/random, models/reacher): LibTorch's own
// printing of a2c_export.cc's kScript on the module's buffers and attributes.
// tests/native_model_test.cc checks that a fresh export still carries it.
const char* const kCode =
    "class SymxActorCritic(Module):\n"
    "  __parameters__ = []\n"
    "  __buffers__ = [\"obs_mean\", \"obs_var\", \"pi_w1\", \"pi_b1\", \"pi_w2\", \"pi_b2\", \"pi_w3\", \"pi_b3\", \"log_std\", \"vf_w1\", \"vf_b1\", \"vf_w2\", \"vf_b2\", \"vf_w3\", \"vf_b3\", ]\n"
    "  obs_mean : Tensor\n"
    "  obs_var : Tensor\n"
    "  pi_w1 : Tensor\n"
    "  pi_b1 : Tensor\n"
    "  pi_w2 : Tensor\n"
    "  pi_b2 : Tensor\n"
    "  pi_w3 : Tensor\n"
    "  pi_b3 : Tensor\n"
    "  log_std : Tensor\n"
    "  vf_w1 : Tensor\n"
    "  vf_b1 : Tensor\n"
    "  vf_w2 : Tensor\n"
    "  vf_b2 : Tensor\n"
    "  vf_w3 : Tensor\n"
    "  vf_b3 : Tensor\n"
    "  normalize_obs : bool\n"
    "  clip_obs : float\n"
    "  epsilon : float\n"
    "  def normalize(self: __torch__.SymxActorCritic,\n"
    "    obs: Tensor) -> Tensor:\n"
    "    normalize_obs = self.normalize_obs\n"
    "    if normalize_obs:\n"
    "      _1 = torch.to(obs, 7)\n"
    "      obs_mean = self.obs_mean\n"
    "      _2 = torch.sub(_1, obs_mean)\n"
    "      obs_var = self.obs_var\n"
    "      epsilon = self.epsilon\n"
    "      _3 = torch.sqrt(torch.add(obs_var, epsilon))\n"
    "      z = torch.div(_2, _3)\n"
    "      clip_obs = self.clip_obs\n"
    "      _4 = torch.neg(clip_obs)\n"
    "      clip_obs0 = self.clip_obs\n"
    "      _5 = torch.to(torch.clamp(z, _4, clip_obs0), 6)\n"
    "      _0 = _5\n"
    "    else:\n"
    "      _0 = torch.to(obs, 6)\n"
    "    return _0\n"
    "  def value(self: __torch__.SymxActorCritic,\n"
    "    obs: Tensor) -> Tensor:\n"
    "    x = (self).normalize(obs, )\n"
    "    vf_b1 = self.vf_b1\n"
    "    vf_w1 = self.vf_w1\n"
    "    h = torch.tanh(torch.addmm(vf_b1, x, vf_w1))\n"
    "    vf_b2 = self.vf_b2\n"
    "    vf_w2 = self.vf_w2\n"
    "    h0 = torch.tanh(torch.addmm(vf_b2, h, vf_w2))\n"
    "    vf_b3 = self.vf_b3\n"
    "    vf_w3 = self.vf_w3\n"
    "    _6 = torch.squeeze(torch.addmm(vf_b3, h0, vf_w3), 1)\n"
    "    return _6\n"
    "  def act(self: __torch__.SymxActorCritic,\n"
    "    obs: Tensor) -> Tensor:\n"
    "    x = (self).normalize(obs, )\n"
    "    pi_b1 = self.pi_b1\n"
    "    pi_w1 = self.pi_w1\n"
    "    h = torch.tanh(torch.addmm(pi_b1, x, pi_w1))\n"
    "    pi_b2 = self.pi_b2\n"
    "    pi_w2 = self.pi_w2\n"
    "    h1 = torch.tanh(torch.addmm(pi_b2, h, pi_w2))\n"
    "    pi_b3 = self.pi_b3\n"
    "    pi_w3 = self.pi_w3\n"
    "    return torch.addmm(pi_b3, h1, pi_w3)\n"
    "  def forward(self: __torch__.SymxActorCritic,\n"
    "    obs: Tensor) -> Tensor:\n"
    "    return (self).act(obs, )\n";

// -- a pickle of a TorchScript module's state, protocol 2, as LibTorch writes it --

struct Value;
using Ref = std::shared_ptr<Value>;  // Python's reference semantics: a dict is filled in place

struct Value {
  enum Kind { kMark, kNone, kBool, kInt, kFloat, kString, kTuple, kDict, kGlobal, kStorage, kTensor, kObject } kind;
  bool b = false;
  int64_t i = 0;
  double f = 0;
  std::string s;                         // string; global "module name"; storage dtype; object class
  std::vector<Ref> items;                // tuple; storage (key, numel); tensor (storage, offset, size, stride)
  std::vector<std::pair<Ref, Ref>> dict;  // dict; object state
  int depth = 0;                          // of nested tuples (kept small: no deep recursion on release)
  explicit Value(Kind k) : kind(k) {}
};

Ref Make(Value::Kind k) { return std::make_shared<Value>(k); }
bool Is(const Ref& v, Value::Kind k) { return v && v->kind == k; }

class Unpickler {
 public:
  explicit Unpickler(const std::string& p) : p_(p) {}

  // The pickled object, or null with why_ set.
  Ref Run() {
    while (at_ < p_.size()) {
      const unsigned char op = p_[at_++];
      switch (op) {
        case 0x80: if (!Skip(1)) return Bad("cut short"); break;  // PROTO
        case '(': stack_.push_back(Make(Value::kMark)); break;
        case ')': stack_.push_back(Make(Value::kTuple)); break;
        case '}': stack_.push_back(Make(Value::kDict)); break;
        case 'N': stack_.push_back(Make(Value::kNone)); break;
        case 0x88: case 0x89: {
          Ref v = Make(Value::kBool);
          v->b = op == 0x88;
          stack_.push_back(v);
          break;
        }
        case 'K': case 'M': case 'J': {
          const int n = op == 'K' ? 1 : op == 'M' ? 2 : 4;
          if (!Has(n)) return Bad("cut short");
          Ref v = Make(Value::kInt);
          uint64_t u = Le(n);
          v->i = n == 4 ? static_cast<int32_t>(static_cast<uint32_t>(u)) : static_cast<int64_t>(u);
          stack_.push_back(v);
          break;
        }
        case 'G': {  // BINFLOAT: big-endian double
          if (!Has(8)) return Bad("cut short");
          uint64_t u = 0;
          for (int k = 0; k < 8; ++k) u = (u << 8) | static_cast<unsigned char>(p_[at_ + k]);
          at_ += 8;
          Ref v = Make(Value::kFloat);
          std::memcpy(&v->f, &u, 8);
          stack_.push_back(v);
          break;
        }
        case 'X': {  // BINUNICODE
          if (!Has(4)) return Bad("cut short");
          const uint64_t n = Le(4);
          if (!Has(n)) return Bad("a string past the end");
          Ref v = Make(Value::kString);
          v->s = p_.substr(at_, n);
          at_ += n;
          stack_.push_back(v);
          break;
        }
        case 'c': {  // GLOBAL module\nname\n
          const std::size_t a = p_.find('\n', at_);
          const std::size_t b = a == std::string::npos ? a : p_.find('\n', a + 1);
          if (b == std::string::npos) return Bad("an unterminated global");
          Ref v = Make(Value::kGlobal);
          v->s = p_.substr(at_, a - at_) + " " + p_.substr(a + 1, b - a - 1);
          at_ = b + 1;
          stack_.push_back(v);
          break;
        }
        case 'q': case 'r': {  // BINPUT, LONG_BINPUT
          const int n = op == 'q' ? 1 : 4;
          if (!Has(n) || stack_.empty()) return Bad("a memo store without a value");
          const uint64_t k = Le(n);
          if (k > p_.size()) return Bad("a memo index out of range");
          memo_[k] = stack_.back();
          break;
        }
        case 'h': case 'j': {  // BINGET, LONG_BINGET
          const int n = op == 'h' ? 1 : 4;
          if (!Has(n)) return Bad("cut short");
          const auto it = memo_.find(Le(n));
          if (it == memo_.end()) return Bad("a memo index never stored");
          stack_.push_back(it->second);
          break;
        }
        case 't': case 0x85: case 0x86: case 0x87: {  // TUPLE, TUPLE1..3
          Ref v = Make(Value::kTuple);
          if (op == 't') {
            if (!PopToMark(&v->items)) return Bad("a tuple without its mark");
          } else {
            const std::size_t n = op - 0x84;
            if (stack_.size() < n) return Bad("a tuple of missing items");
            v->items.assign(stack_.end() - n, stack_.end());
            stack_.resize(stack_.size() - n);
          }
          for (const Ref& item : v->items) v->depth = std::max(v->depth, item->depth + 1);
          if (v->depth > 8) return Bad("tuples nested deeper than a module's state");
          stack_.push_back(v);
          break;
        }
        case 'Q': {  // BINPERSID: ('storage', torch.XStorage, key, 'cpu', numel)
          Ref pid = Pop();
          Ref v = Storage(pid);
          if (!v) return Bad("a persistent id that is no CPU float or double storage");
          stack_.push_back(v);
          break;
        }
        case 'R': {  // REDUCE
          Ref args = Pop(), fn = Pop();
          Ref v = Reduce(fn, args);
          if (!v) return Bad("a call other than a tensor's or an empty OrderedDict's");
          stack_.push_back(v);
          break;
        }
        case 0x81: {  // NEWOBJ cls () -> an object of the module's class
          Ref args = Pop(), cls = Pop();
          if (!cls || cls->kind != Value::kGlobal || !args || args->kind != Value::kTuple || !args->items.empty()) {
            return Bad("an object other than a module");
          }
          Ref v = Make(Value::kObject);
          v->s = cls->s;
          stack_.push_back(v);
          break;
        }
        case 's': case 'u': {  // SETITEM, SETITEMS
          std::vector<Ref> kv;
          if (op == 'u') {
            if (!PopToMark(&kv)) return Bad("items without their mark");
          } else {
            Ref val = Pop(), key = Pop();
            kv = {key, val};
          }
          if (stack_.empty() || stack_.back()->kind != Value::kDict || kv.size() % 2 != 0) {
            return Bad("items set on something other than a dict");
          }
          for (std::size_t k = 0; k < kv.size(); k += 2) {
            // names to numbers, strings or tensors only: no container goes into a dict, so no cycle forms
            if (!Is(kv[k], Value::kString) || !kv[k + 1] || kv[k + 1]->kind == Value::kMark ||
                kv[k + 1]->kind == Value::kTuple || kv[k + 1]->kind == Value::kDict ||
                kv[k + 1]->kind == Value::kObject || kv[k + 1]->kind == Value::kGlobal) {
              return Bad("a dict item other than a name and a number, string or tensor");
            }
            stack_.back()->dict.emplace_back(kv[k], kv[k + 1]);
          }
          break;
        }
        case 'b': {  // BUILD: the module's state dict
          Ref state = Pop();
          if (!state || state->kind != Value::kDict || stack_.empty() || stack_.back()->kind != Value::kObject ||
              !stack_.back()->dict.empty()) {
            return Bad("a build of something other than a module from a dict");
          }
          stack_.back()->dict = state->dict;
          break;
        }
        case '.':  // STOP
          if (stack_.size() != 1 || at_ != p_.size()) return Bad("a stack or bytes left at its end");
          return stack_.back();
        default:
          return Bad("opcode " + std::to_string(op) + ", which the trainer's exports do not use");
      }
      if (stack_.size() > p_.size()) return Bad("a stack deeper than its bytes");
    }
    return Bad("no STOP at its end");
  }

  const std::string& why() const { return why_; }

 private:
  bool Has(uint64_t n) const { return p_.size() - at_ >= n; }
  bool Skip(uint64_t n) {
    if (!Has(n)) return false;
    at_ += n;
    return true;
  }
  uint64_t Le(int n) {
    uint64_t v = 0;
    for (int k = n - 1; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(p_[at_ + k]);
    at_ += n;
    return v;
  }
  Ref Pop() {
    if (stack_.empty() || stack_.back()->kind == Value::kMark) return nullptr;
    Ref v = stack_.back();
    stack_.pop_back();
    return v;
  }
  bool PopToMark(std::vector<Ref>* out) {
    std::size_t k = stack_.size();
    while (k > 0 && stack_[k - 1]->kind != Value::kMark) --k;
    if (k == 0) return false;
    out->assign(stack_.begin() + k, stack_.end());
    stack_.resize(k - 1);
    return true;
  }
  Ref Bad(const std::string& what) {
    if (why_.empty()) why_ = what;
    return nullptr;
  }

  static Ref Storage(const Ref& pid) {
    if (!Is(pid, Value::kTuple) || pid->items.size() != 5) return nullptr;
    const auto& t = pid->items;
    if (!Is(t[0], Value::kString) || t[0]->s != "storage" || !Is(t[1], Value::kGlobal) || !Is(t[2], Value::kString) ||
        !Is(t[3], Value::kString) || t[3]->s != "cpu" || !Is(t[4], Value::kInt) || t[4]->i < 0) {
      return nullptr;
    }
    if (t[1]->s != "torch FloatStorage" && t[1]->s != "torch DoubleStorage") return nullptr;
    Ref v = Make(Value::kStorage);
    v->s = t[1]->s == "torch FloatStorage" ? "f" : "d";
    v->items = {t[2], t[4]};
    return v;
  }

  static Ref Reduce(const Ref& fn, const Ref& args) {
    if (!Is(fn, Value::kGlobal) || !Is(args, Value::kTuple)) return nullptr;
    if (fn->s == "collections OrderedDict" && args->items.empty()) return Make(Value::kDict);
    // _rebuild_tensor_v2(storage, offset, size, stride, requires_grad, backward_hooks)
    if (fn->s != "torch._utils _rebuild_tensor_v2" || args->items.size() != 6) return nullptr;
    const auto& a = args->items;
    if (!Is(a[0], Value::kStorage) || !Is(a[1], Value::kInt) || !Is(a[2], Value::kTuple) || !Is(a[3], Value::kTuple) ||
        !Is(a[4], Value::kBool) || !Is(a[5], Value::kDict) || !a[5]->dict.empty()) {
      return nullptr;
    }
    for (const Ref* shape : {&a[2], &a[3]}) {
      for (const Ref& n : (*shape)->items) {
        if (!Is(n, Value::kInt)) return nullptr;  // a tensor holds no container (see SETITEMS)
      }
    }
    Ref v = Make(Value::kTensor);
    v->items = {a[0], a[1], a[2], a[3]};
    return v;
  }

  const std::string& p_;
  std::size_t at_ = 0;
  std::vector<Ref> stack_;
  std::map<uint64_t, Ref> memo_;
  std::string why_;
};

// A tensor's numbers out of its storage entry, row-major; false with *why.
bool CopyTensor(const Ref& t, const std::map<std::string, std::string>& entries, const std::string& name,
                ExportedTensor* out, std::string* why) {
  const Ref& storage = t->items[0];
  const std::string& key = storage->items[0]->s;
  const int64_t numel = storage->items[1]->i, offset = t->items[1]->i;
  const auto& size = t->items[2]->items;
  const auto& stride = t->items[3]->items;
  const auto data = entries.find("data/" + key);
  const std::size_t width = storage->s == "f" ? 4 : 8;
  if (data == entries.end() || numel > static_cast<int64_t>(data->second.size() / width) ||
      data->second.size() != static_cast<std::size_t>(numel) * width) {
    *why = "'" + name + "' has no storage of its size";
    return false;
  }
  if (size.size() != stride.size() || size.empty() || size.size() > 2 || offset < 0) {
    *why = "'" + name + "' is not a 1-d or 2-d tensor";
    return false;
  }
  out->dtype = storage->s[0];
  int64_t count = 1, last = offset;  // the furthest element, within the storage
  for (std::size_t d = 0; d < size.size(); ++d) {
    if (!Is(size[d], Value::kInt) || !Is(stride[d], Value::kInt) || size[d]->i < 1 || size[d]->i > (1 << 24) ||
        stride[d]->i < 0 || stride[d]->i > numel) {
      *why = "'" + name + "' has an empty or odd shape";
      return false;
    }
    out->shape.push_back(size[d]->i);
    count *= size[d]->i;
    last += (size[d]->i - 1) * stride[d]->i;
    if (count > numel) {  // a broadcast view (stride 0) of more elements than its storage: not the trainer's
      *why = "'" + name + "' has more elements than its storage";
      return false;
    }
  }
  if (last >= numel) {
    *why = "'" + name + "' reaches past its storage";
    return false;
  }
  const int64_t cols = out->shape.back();
  const int64_t row_stride = out->shape.size() == 2 ? stride[0]->i : 0;
  const int64_t col_stride = stride.back()->i;
  out->values.resize(static_cast<std::size_t>(count));
  const char* base = data->second.data();
  for (int64_t k = 0; k < count; ++k) {
    const int64_t element = offset + (k / cols) * row_stride + (k % cols) * col_stride;
    if (width == 4) {
      float f;
      std::memcpy(&f, base + element * 4, 4);  // little-endian on x86-64, as LibTorch writes it
      out->values[k] = f;
    } else {
      std::memcpy(&out->values[k], base + element * 8, 8);
    }
  }
  return true;
}

}  // namespace

const std::string& TrainerExportCode() {
  static const std::string code = kCode;
  return code;
}

std::optional<TrainerExport> ReadTrainerExport(const std::map<std::string, std::string>& entries, std::string* why) {
  auto entry = [&](const char* name) -> const std::string* {
    const auto it = entries.find(name);
    return it == entries.end() ? nullptr : &it->second;
  };
  const std::string* code = entry("code/__torch__.py");
  if (code == nullptr || *code != TrainerExportCode()) {
    *why = "not an export of symx's trainer (its TorchScript code is another program)";
    return std::nullopt;
  }
  for (const auto& [name, bytes] : entries) {
    if (name.compare(0, 5, "code/") == 0 && name != "code/__torch__.py" && name != "code/__torch__.py.debug_pkl") {
      *why = "not an export of symx's trainer (it has the code file '" + name + "')";
      return std::nullopt;
    }
  }
  const std::string* constants = entry("constants.pkl");
  const std::string* version = entry("version");
  const std::string* data = entry("data.pkl");
  if (constants == nullptr || *constants != std::string("\x80\x02).", 4) || version == nullptr || *version != "4\n" ||
      data == nullptr) {
    *why = "not an export of symx's trainer (other constants or archive version)";
    return std::nullopt;
  }
  Unpickler unpickler(*data);
  const Ref module = unpickler.Run();
  if (!module || module->kind != Value::kObject || module->s != "__torch__ SymxActorCritic") {
    *why = "data.pkl is not the trainer's module state" + (unpickler.why().empty() ? "" : ": " + unpickler.why());
    return std::nullopt;
  }
  TrainerExport out;
  int attributes = 0;
  for (const auto& [key, value] : module->dict) {
    if (key->kind != Value::kString) {
      *why = "data.pkl has a state key that is no name";
      return std::nullopt;
    }
    const std::string& name = key->s;
    if (value->kind == Value::kTensor) {
      // only the buffers the code declares: each copy is bounded by its storage, and their number
      // by this list (many names on one storage would otherwise multiply the memory a file costs)
      static const char* const kBuffers[] = {"obs_mean", "obs_var", "pi_w1", "pi_b1", "pi_w2", "pi_b2", "pi_w3",
                                             "pi_b3", "log_std", "vf_w1", "vf_b1", "vf_w2", "vf_b2", "vf_w3", "vf_b3"};
      if (std::find(std::begin(kBuffers), std::end(kBuffers), name) == std::end(kBuffers)) {
        *why = "data.pkl has the tensor '" + name + "', which the trainer's module does not";
        return std::nullopt;
      }
      ExportedTensor t;
      if (!CopyTensor(value, entries, name, &t, why)) return std::nullopt;
      if (!out.buffers.emplace(name, std::move(t)).second) {
        *why = "data.pkl names '" + name + "' twice";
        return std::nullopt;
      }
    } else if (name == "normalize_obs" && value->kind == Value::kBool) {
      out.normalize_obs = value->b;
      attributes |= 1;
    } else if (name == "clip_obs" && value->kind == Value::kFloat) {
      out.clip_obs = value->f;
      attributes |= 2;
    } else if (name == "epsilon" && value->kind == Value::kFloat) {
      out.epsilon = value->f;
      attributes |= 4;
    } else {
      *why = "data.pkl has the attribute '" + name + "', which the trainer's module does not";
      return std::nullopt;
    }
  }
  if (attributes != 7) {
    *why = "data.pkl lacks normalize_obs, clip_obs or epsilon";
    return std::nullopt;
  }
  return out;
}

}  // namespace symx
