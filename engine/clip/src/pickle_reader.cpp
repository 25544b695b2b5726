// Pickle virtual machine for torch.save'd state dicts and the module objects
// of TorchScript archives. Only the opcodes and globals those writers emit for
// containers of tensors are understood; anything else is reported by name
// instead of guessed at.
#include "pickle_reader.h"

#include <ATen/ATen.h>

#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <type_traits>
#include <unordered_map>
#include <variant>
#include <vector>

#include "r3m/core/errors.h"
#include "r3m/core/printable.h"

namespace r3m::clip::detail {

namespace {

struct Value;
using ValuePtr = std::shared_ptr<Value>;

struct Global {
  std::string module, name;
  std::string full() const { return module + "." + name; }
};
struct Tuple {
  std::vector<ValuePtr> items;
};
struct List {
  std::vector<ValuePtr> items;
};
struct Dict {
  std::vector<std::pair<ValuePtr, ValuePtr>> items;
};
struct Storage {
  at::Tensor flat;  // 1-D, the whole storage
};
// A `__torch__.*` instance (TorchScript module): NEWOBJ makes it empty, BUILD
// gives it its attribute dict once. Data only: nothing of it is ever called.
struct Object {
  std::string type;
  ValuePtr state;  // a Dict after BUILD
};
struct Mark {};
struct None {};

// One pickle value. Containers are shared so that memo references alias.
struct Value {
  std::variant<None, bool, int64_t, double, std::string, Global, Tuple, List, Dict, Storage, at::Tensor, Object, Mark> v;
};

// Bounds far above any state dict (ViT-L/14 needs ~20k objects and a nesting
// depth of 4) that stop hostile pickles before they exhaust memory or stack.
constexpr size_t kMaxObjects = size_t{1} << 21;
constexpr size_t kMaxMemo = size_t{1} << 20;
constexpr int kMaxDepth = 64;

// The only globals a torch.save file of tensors names; REDUCE calls are
// further limited to the callables among them.
bool allowed_global(const std::string& module, const std::string& name) {
  static const std::set<std::string> callables = {
      "collections.OrderedDict", "torch._utils._rebuild_tensor_v2", "torch._utils._rebuild_tensor",
      "torch._utils._rebuild_parameter", "torch._utils._rebuild_parameter_with_state"};
  const bool storage_type = module == "torch" && name.size() > 7 && name.rfind("Storage") == name.size() - 7;
  return storage_type || callables.count(module + "." + name) > 0;
}

// TorchScript's pickler names module classes "__torch__.<qualified path>".
bool script_class(const std::string& module, const std::string& name) {
  return !name.empty() && (module == "__torch__" || module.rfind("__torch__.", 0) == 0);
}

// What TorchScript's pickler wraps typed lists (build_intlist([1, 2])) and
// lists and dicts of attributes (restore_type_tag(value, "List[int]")) in.
// Each returns its first argument, which is all that is done with them here.
bool script_helper(const std::string& module, const std::string& name) {
  static const std::set<std::string> helpers = {"build_intlist",    "build_doublelist", "build_boollist",
                                                "build_tensorlist", "restore_type_tag"};
  return module == "torch.jit._pickle" && helpers.count(name) > 0;
}

at::ScalarType storage_dtype(const std::string& name, const std::string& where) {
  static const std::map<std::string, at::ScalarType> types = {
      {"FloatStorage", at::kFloat}, {"HalfStorage", at::kHalf},   {"BFloat16Storage", at::kBFloat16},
      {"DoubleStorage", at::kDouble}, {"LongStorage", at::kLong}, {"IntStorage", at::kInt},
      {"ShortStorage", at::kShort}, {"CharStorage", at::kChar},   {"ByteStorage", at::kByte},
      {"BoolStorage", at::kBool}};
  const auto it = types.find(name);
  if (it == types.end()) throw ModelError(where + ": unsupported tensor storage type torch." + printable(name, 80));
  return it->second;
}

class Machine {
 public:
  // `script_objects` admits `__torch__.*` classes (TorchScript module pickles only).
  Machine(const std::string& data, const RecordLoader& records, const std::string& where, bool script_objects)
      : data_(data), records_(records), where_(where), script_objects_(script_objects) {}
  Machine(const Machine&) = delete;
  Machine& operator=(const Machine&) = delete;
  // Containers may nest 10^6 deep or contain themselves: empty each one while
  // `objects_` still owns them all, so no destructor recurses or leaks a cycle.
  ~Machine() {
    stack_.clear();
    memo_.clear();
    for (const ValuePtr& v : objects_) {
      if (auto* t = std::get_if<Tuple>(&v->v)) t->items.clear();
      if (auto* l = std::get_if<List>(&v->v)) l->items.clear();
      if (auto* d = std::get_if<Dict>(&v->v)) d->items.clear();
      if (auto* o = std::get_if<Object>(&v->v)) o->state.reset();
    }
  }

  ValuePtr run();
  [[noreturn]] void fail(const std::string& what) const {
    throw ModelError(where_ + ": " + what + " at byte " + std::to_string(pos_) + " of data.pkl");
  }

 private:
  const std::string& data_;
  const RecordLoader& records_;
  const std::string& where_;
  const bool script_objects_;
  size_t pos_ = 0;
  std::vector<ValuePtr> stack_;
  std::unordered_map<int64_t, ValuePtr> memo_;
  std::map<std::string, at::Tensor> storages_;
  std::vector<ValuePtr> objects_;  // every value made, for the bounded, non-recursive teardown
  size_t links_ = 0;               // items put into dicts and lists so far

  void count_links(size_t n);

  ValuePtr make(decltype(Value::v) v) {
    if (objects_.size() >= kMaxObjects)
      fail("pickle builds more than " + std::to_string(kMaxObjects) + " objects (not a state dict)");
    objects_.push_back(std::make_shared<Value>(Value{std::move(v)}));
    return objects_.back();
  }
  void push(decltype(Value::v) v) { stack_.push_back(make(std::move(v))); }
  void memoize(int64_t key) {
    if (memo_.size() >= kMaxMemo && !memo_.count(key))
      fail("pickle memo grows past " + std::to_string(kMaxMemo) + " entries (not a state dict)");
    memo_[key] = top();
  }
  Global global(std::string module, std::string name) const {
    if (!allowed_global(module, name) &&
        !(script_objects_ && (script_class(module, name) || script_helper(module, name))))
      throw ModelError(where_ + ": data.pkl refers to " + printable(module + "." + name, 80) +
                       ", which a weights file of tensors does not contain (refused; is this a CLIP state dict?)");
    return Global{std::move(module), std::move(name)};
  }
  void need(size_t n) const {
    if (pos_ + n > data_.size()) fail("pickle stream ends early (truncated file?)");
  }
  uint64_t read_uint(size_t n) {
    need(n);
    uint64_t v = 0;
    for (size_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(data_[pos_ + i])) << (8 * i);
    pos_ += n;
    return v;
  }
  std::string read_bytes(size_t n) {
    need(n);
    std::string s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string read_line() {
    const size_t end = data_.find('\n', pos_);
    if (end == std::string::npos) fail("pickle stream ends early (truncated file?)");
    std::string s = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  ValuePtr pop() {
    if (stack_.empty()) fail("malformed pickle (stack underflow)");
    ValuePtr v = stack_.back();
    stack_.pop_back();
    return v;
  }
  ValuePtr& top() {
    if (stack_.empty()) fail("malformed pickle (empty stack)");
    return stack_.back();
  }
  std::vector<ValuePtr> pop_to_mark() {
    std::vector<ValuePtr> items;
    while (true) {
      ValuePtr v = pop();
      if (std::holds_alternative<Mark>(v->v)) break;
      items.push_back(std::move(v));
    }
    return {items.rbegin(), items.rend()};
  }
  bool step(unsigned char op);
  bool push_literal(unsigned char op);
  void set_items(const std::vector<ValuePtr>& kv);
  void append_items(const std::vector<ValuePtr>& items);
  ValuePtr reduce(const ValuePtr& callable, const ValuePtr& args);
  ValuePtr new_object(const ValuePtr& cls, const ValuePtr& args);
  void build(const ValuePtr& target, const ValuePtr& state);
  ValuePtr rebuild_tensor(const Tuple& args);
  ValuePtr persistent_load(const ValuePtr& pid);
  int64_t as_int(const ValuePtr& v) const {
    if (const auto* i = std::get_if<int64_t>(&v->v)) return *i;
    if (const auto* b = std::get_if<bool>(&v->v)) return *b ? 1 : 0;
    fail("expected an integer in a tensor description");
  }
  std::vector<int64_t> as_ints(const ValuePtr& v) const {
    const auto* t = std::get_if<Tuple>(&v->v);
    if (!t) fail("expected a tuple of integers in a tensor description");
    std::vector<int64_t> out;
    for (const auto& item : t->items) out.push_back(as_int(item));
    return out;
  }
};

void Machine::count_links(size_t n) {
  links_ += n;
  if (links_ > kMaxObjects) fail("pickle fills containers with more than " + std::to_string(kMaxObjects) + " items");
}

void Machine::set_items(const std::vector<ValuePtr>& kv) {
  count_links(kv.size());
  auto* dict = std::get_if<Dict>(&top()->v);
  if (!dict) fail("SETITEMS on something that is not a dict");
  if (kv.size() % 2 != 0) fail("odd number of items in SETITEMS");
  for (size_t i = 0; i < kv.size(); i += 2) dict->items.emplace_back(kv[i], kv[i + 1]);
}

void Machine::append_items(const std::vector<ValuePtr>& items) {
  count_links(items.size());
  auto* list = std::get_if<List>(&top()->v);
  if (!list) fail("APPENDS on something that is not a list");
  list->items.insert(list->items.end(), items.begin(), items.end());
}

ValuePtr Machine::persistent_load(const ValuePtr& pid) {
  const auto* t = std::get_if<Tuple>(&pid->v);
  if (!t || t->items.size() < 5) fail("unexpected persistent id (not a torch storage)");
  const auto* type = std::get_if<Global>(&t->items[1]->v);
  const auto* key = std::get_if<std::string>(&t->items[2]->v);
  if (!type || !key) fail("unexpected persistent id (not a torch storage)");
  // torch.save names storages 0, 1, ...; a key is never a path to follow.
  if (key->empty() || key->find('/') != std::string::npos || key->find('\\') != std::string::npos ||
      key->find("..") != std::string::npos)
    fail("storage key '" + printable(*key, 80) + "' is not a plain record name (refused)");
  const at::ScalarType dtype = storage_dtype(type->name, where_);
  const int64_t numel = as_int(t->items[4]);
  if (numel < 0) fail("negative storage size " + std::to_string(numel));
  auto found = storages_.find(*key);
  if (found == storages_.end()) {
    const at::Tensor bytes = records_(*key);
    if (!bytes.defined() || bytes.scalar_type() != at::kByte || bytes.dim() != 1 || !bytes.is_contiguous())
      fail("the record loader gave no byte tensor for data/" + printable(*key, 80));
    // Compared by division: numel * element size can overflow.
    if (static_cast<uint64_t>(numel) > static_cast<uint64_t>(bytes.numel()) / at::elementSize(dtype))
      throw ModelError(where_ + ": storage data/" + printable(*key, 80) + " holds " + std::to_string(bytes.numel()) +
                       " bytes, too few for the " + std::to_string(numel) + " elements data.pkl declares" +
                       " (truncated or damaged file?)");
    // The record's own buffer, typed: no copy (a ViT-B/32 archive is 350 MB).
    // An empty storage gets no pointer into it (an empty record has none).
    const at::TensorOptions options = at::TensorOptions().dtype(dtype);
    at::Tensor flat = numel == 0 ? at::empty({0}, options)
                                 : at::from_blob(bytes.data_ptr(), {numel}, [bytes](void*) {}, options);
    found = storages_.emplace(*key, flat).first;
  }
  return make(Storage{found->second});
}

ValuePtr Machine::rebuild_tensor(const Tuple& args) {
  if (args.items.size() < 4) fail("_rebuild_tensor_v2 with too few arguments");
  const auto* storage = std::get_if<Storage>(&args.items[0]->v);
  if (!storage) fail("_rebuild_tensor_v2 without a storage");
  const int64_t offset = as_int(args.items[1]);
  const std::vector<int64_t> size = as_ints(args.items[2]);
  const std::vector<int64_t> stride = as_ints(args.items[3]);
  if (size.size() != stride.size()) fail("tensor size and stride disagree in rank");
  if (offset < 0) fail("negative tensor storage offset");
  // The view's last element and its element count, overflow-checked: a weight
  // tensor never holds more elements than its storage.
  int64_t last = offset, numel = 1;
  for (size_t d = 0; d < size.size(); ++d) {
    if (size[d] < 0 || stride[d] < 0) fail("negative tensor size or stride");
    int64_t reach = 0;
    if (__builtin_mul_overflow(numel, size[d], &numel)) fail("tensor size or stride too large");
    if (size[d] > 0 && (__builtin_mul_overflow(size[d] - 1, stride[d], &reach) ||
                        __builtin_add_overflow(last, reach, &last)))
      fail("tensor size or stride too large");
  }
  if (numel > 0 && (last >= storage->flat.numel() || numel > storage->flat.numel()))
    fail("tensor view reaches past its storage");
  return make(storage->flat.as_strided(size, stride, offset).contiguous());
}

ValuePtr Machine::reduce(const ValuePtr& callable, const ValuePtr& args) {
  const auto* g = std::get_if<Global>(&callable->v);
  const auto* a = std::get_if<Tuple>(&args->v);
  if (!g || !a) fail("REDUCE of something that is not a known global");
  const std::string name = g->full();
  if (name == "collections.OrderedDict") return make(Dict{});
  if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor") return rebuild_tensor(*a);
  if (script_helper(g->module, g->name)) {  // admitted in TorchScript pickles only
    if (a->items.empty()) fail(printable(name, 80) + " without arguments");
    return a->items[0];
  }
  if (name == "torch._utils._rebuild_parameter" || name == "torch._utils._rebuild_parameter_with_state") {
    if (a->items.empty() || !std::holds_alternative<at::Tensor>(a->items[0]->v)) fail("malformed parameter");
    return a->items[0];
  }
  throw ModelError(where_ + ": data.pkl calls " + printable(name, 80) +
                   ", which a weights file of tensors does not contain; is this a CLIP state dict?");
}

// NEWOBJ: only `__torch__.*` classes (admitted by global() in script mode),
// without arguments, as TorchScript's pickler writes them. No constructor runs.
ValuePtr Machine::new_object(const ValuePtr& cls, const ValuePtr& args) {
  const auto* g = std::get_if<Global>(&cls->v);
  const auto* a = std::get_if<Tuple>(&args->v);
  if (!g || !script_class(g->module, g->name))
    fail("NEWOBJ of something that is not a TorchScript module class");
  if (!a || !a->items.empty()) fail("NEWOBJ of " + printable(g->full(), 80) + " with arguments (not a TorchScript module)");
  return make(Object{g->full(), nullptr});
}

// BUILD: an object's attributes, set once from a dict. On anything else the
// state is dropped (an OrderedDict's _metadata; tensors need no state).
void Machine::build(const ValuePtr& target, const ValuePtr& state) {
  auto* object = std::get_if<Object>(&target->v);
  if (!object) return;
  if (object->state) fail("BUILD of " + printable(object->type, 80) + " twice");
  if (!std::holds_alternative<Dict>(state->v))
    fail("BUILD of " + printable(object->type, 80) + " from something that is not a dict of attributes" +
         " (a class with __setstate__ is not supported)");
  object->state = state;
}

// A constant, number, string or global pushed on the stack; false for any other opcode.
bool Machine::push_literal(unsigned char op) {
  switch (op) {
    case '}': push(Dict{}); break;                      // EMPTY_DICT
    case ']': push(List{}); break;                      // EMPTY_LIST
    case ')': push(Tuple{}); break;                     // EMPTY_TUPLE
    case 'N': push(None{}); break;
    case 0x88: push(true); break;                       // NEWTRUE
    case 0x89: push(false); break;                      // NEWFALSE
    case 'K': push(static_cast<int64_t>(read_uint(1))); break;
    case 'M': push(static_cast<int64_t>(read_uint(2))); break;
    case 'J': push(static_cast<int64_t>(static_cast<int32_t>(read_uint(4)))); break;
    case 0x8a: {                                        // LONG1
      const size_t n = read_uint(1);
      if (n > 8) fail("integer too large");
      uint64_t v = n ? read_uint(n) : 0;
      if (n > 0 && n < 8 && (v >> (8 * n - 1)) & 1) v |= ~uint64_t{0} << (8 * n);
      stack_.push_back(make(static_cast<int64_t>(v)));
      break;
    }
    case 'G': {                                         // BINFLOAT (big-endian)
      need(8);
      uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = (bits << 8) | static_cast<unsigned char>(data_[pos_ + i]);
      pos_ += 8;
      double d;
      std::memcpy(&d, &bits, 8);
      stack_.push_back(make(d));
      break;
    }
    case 'X': push(read_bytes(read_uint(4))); break;    // BINUNICODE
    case 0x8c: push(read_bytes(read_uint(1))); break;   // SHORT_BINUNICODE
    case 'T': push(read_bytes(read_uint(4))); break;    // BINSTRING
    case 'U': push(read_bytes(read_uint(1))); break;    // SHORT_BINSTRING
    case 'C': push(read_bytes(read_uint(1))); break;    // SHORT_BINBYTES
    case 'B': push(read_bytes(read_uint(4))); break;    // BINBYTES
    case 'c': {                                                             // GLOBAL
      std::string module = read_line();
      std::string name = read_line();
      push(global(std::move(module), std::move(name)));
      break;
    }
    case 0x93: {                                                            // STACK_GLOBAL
      const ValuePtr name = pop(), module = pop();
      const auto* n = std::get_if<std::string>(&name->v);
      const auto* m = std::get_if<std::string>(&module->v);
      if (!n || !m) fail("STACK_GLOBAL without names");
      push(global(*m, *n));
      break;
    }
    default: return false;
  }
  return true;
}

// One opcode; false on STOP.
bool Machine::step(unsigned char op) {
  if (push_literal(op)) return true;
  switch (op) {
    case 0x80: read_uint(1); break;                     // PROTO
    case 0x95: read_uint(8); break;                     // FRAME
    case '.': return false;                             // STOP
    case '(': push(Mark{}); break;                      // MARK
    case 'q': memoize(static_cast<int64_t>(read_uint(1))); break;           // BINPUT
    case 'r': memoize(static_cast<int64_t>(read_uint(4))); break;           // LONG_BINPUT
    case 0x94: memoize(static_cast<int64_t>(memo_.size())); break;          // MEMOIZE
    case 'h':
    case 'j': {                                                             // BINGET / LONG_BINGET
      const auto it = memo_.find(static_cast<int64_t>(read_uint(op == 'h' ? 1 : 4)));
      if (it == memo_.end()) fail("reference to an unknown memo entry");
      if (stack_.size() >= kMaxObjects) fail("pickle stack grows past " + std::to_string(kMaxObjects) + " entries");
      stack_.push_back(it->second);
      break;
    }
    case 't': push(Tuple{pop_to_mark()}); break;        // TUPLE
    case 0x85: { auto a = pop(); push(Tuple{{a}}); break; }
    case 0x86: { auto b = pop(), a = pop(); push(Tuple{{a, b}}); break; }
    case 0x87: { auto c = pop(), b = pop(), a = pop(); push(Tuple{{a, b, c}}); break; }
    case 'l': push(List{pop_to_mark()}); break;         // LIST
    case 'a': { auto v = pop(); append_items({v}); break; }                 // APPEND
    case 'e': append_items(pop_to_mark()); break;                           // APPENDS
    case 's': { auto v = pop(), k = pop(); set_items({k, v}); break; }      // SETITEM
    case 'u': set_items(pop_to_mark()); break;                              // SETITEMS
    case 'Q': { auto pid = pop(); stack_.push_back(persistent_load(pid)); break; }  // BINPERSID
    case 'R': { auto args = pop(), callable = pop(); stack_.push_back(reduce(callable, args)); break; }
    case 0x81: { auto args = pop(), cls = pop(); stack_.push_back(new_object(cls, args)); break; }  // NEWOBJ
    case 'b': { auto state = pop(); build(top(), state); break; }                                   // BUILD
    default: {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", op);
      fail(std::string("unsupported pickle opcode ") + hex + " (not a torch.save file of tensors?)");
    }
  }
  return true;
}

ValuePtr Machine::run() {
  while (true) {
    need(1);
    const auto op = static_cast<unsigned char>(data_[pos_++]);
    if (!step(op)) break;
  }
  return pop();
}

// Walks dicts down to tensors. Depth, cycles and the number of visits are
// bounded: memo references can make a dict contain itself, or make a small
// pickle describe exponentially many paths.
class Collector {
 public:
  Collector(const Machine& machine, StateDict& out) : machine_(machine), out_(out) {}

  void collect(const ValuePtr& value, const std::string& prefix, int depth) {
    if (++visits_ > kMaxObjects) machine_.fail("data.pkl reaches too many values (not a state dict)");
    if (const auto* t = std::get_if<at::Tensor>(&value->v)) {
      out_[prefix] = *t;
      return;
    }
    const auto* dict = std::get_if<Dict>(&value->v);
    if (!dict) return;  // ints, strings, hyperparameters stored beside the weights
    if (depth > kMaxDepth) machine_.fail("dicts nest deeper than " + std::to_string(kMaxDepth) + " levels");
    if (!on_path_.insert(value.get()).second) machine_.fail("a dict contains itself");
    for (const auto& [key, item] : dict->items) {
      const auto* name = std::get_if<std::string>(&key->v);
      if (!name) continue;
      collect(item, prefix.empty() ? *name : prefix + "." + *name, depth + 1);
    }
    on_path_.erase(value.get());
  }

 private:
  const Machine& machine_;
  StateDict& out_;
  std::set<const Value*> on_path_;
  size_t visits_ = 0;
};

// Turns pickled `__torch__.*` objects into ScriptModules. Each object is
// converted once (a submodule stored twice is shared, not copied), and an
// object that contains itself, or nesting past kMaxDepth, is refused.
class ModuleBuilder {
 public:
  explicit ModuleBuilder(const Machine& machine) : machine_(machine) {}

  std::shared_ptr<const ScriptModule> module(const Value& value, int depth) {
    const auto done = converted_.find(&value);
    if (done != converted_.end()) return done->second;
    const auto& object = std::get<Object>(value.v);
    const std::string type = printable(object.type, 80);
    if (depth > kMaxDepth) machine_.fail("modules nest deeper than " + std::to_string(kMaxDepth) + " levels");
    if (!object.state) machine_.fail("module " + type + " has no attributes (no BUILD)");
    if (!on_path_.insert(&value).second) machine_.fail("module " + type + " contains itself");
    auto out = std::make_shared<ScriptModule>();
    out->type = object.type;
    for (const auto& [key, item] : std::get<Dict>(object.state->v).items) {
      const auto* name = std::get_if<std::string>(&key->v);
      if (!name) machine_.fail("module " + type + " has an attribute name that is not text");
      if (!out->attributes.emplace(*name, attribute(*item, depth)).second)
        machine_.fail("module " + type + " sets attribute " + printable(*name, 80) + " twice");
    }
    on_path_.erase(&value);
    converted_.emplace(&value, out);
    return out;
  }

 private:
  ScriptValue attribute(const Value& item, int depth) {
    return std::visit(
        [&](const auto& v) -> ScriptValue {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, int64_t> || std::is_same_v<T, double> ||
                        std::is_same_v<T, std::string> || std::is_same_v<T, at::Tensor>)
            return v;
          else if constexpr (std::is_same_v<T, Object>)
            return module(item, depth + 1);
          else
            return std::monostate{};  // None, containers: content not kept
        },
        item.v);
  }

  const Machine& machine_;
  std::set<const Value*> on_path_;
  std::map<const Value*, std::shared_ptr<const ScriptModule>> converted_;
};

}  // namespace

ScriptModule unpickle_script_module(const std::string& pickle, const RecordLoader& records, const std::string& where) {
  Machine machine(pickle, records, where, /*script_objects=*/true);
  const ValuePtr root = machine.run();
  if (!std::holds_alternative<Object>(root->v))
    throw ModelError(where + ": data.pkl holds no TorchScript module object (is this a TorchScript archive?)");
  return *ModuleBuilder(machine).module(*root, 0);
}

StateDict unpickle_state_dict(const std::string& pickle, const RecordLoader& records, const std::string& where) {
  Machine machine(pickle, records, where, /*script_objects=*/false);
  const ValuePtr root = machine.run();
  if (!std::holds_alternative<Dict>(root->v))
    throw ModelError(where + ": data.pkl holds no dict of tensors; save the weights with torch.save(model.state_dict())");
  StateDict out;
  Collector(machine, out).collect(root, "", 0);
  return out;
}

}  // namespace r3m::clip::detail
