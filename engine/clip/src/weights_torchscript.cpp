// TorchScript archives (OpenAI's released .pt files) read as data: the module
// object of data.pkl through our restricted pickle reader. libtorch's
// torch::jit::load compiles the archive's code/ records first, and its
// source importer crashes on damaged ones (a one-byte change segfaulted in
// ScriptTypeParser::parseClassConstant, tests/data/fuzz_regressions/weights),
// so it is not used on files we are given.
#include "pickle_reader.h"
#include "r3m/clip/script_module.h"
#include "r3m/clip/weights.h"
#include "r3m/core/errors.h"
#include "r3m/core/printable.h"
#include "torch_zip.h"

namespace r3m::clip {

namespace {

// Far above CLIP's ~400 tensors (RN50x64: ~1000); a module stored under many
// names (memo references) could otherwise describe exponentially many paths.
constexpr size_t kMaxTensorPaths = size_t{1} << 16;
constexpr size_t kMaxVisits = size_t{1} << 20;
constexpr int kMaxDepth = 64;

class TensorCollector {
 public:
  TensorCollector(const std::string& where, StateDict& out) : where_(where), out_(out) {}

  void collect(const ScriptModule& module, const std::string& prefix, int depth) {
    if (depth > kMaxDepth) fail("modules nest deeper than " + std::to_string(kMaxDepth) + " levels");
    for (const auto& [name, value] : module.attributes) {
      if (++visits_ > kMaxVisits) fail("the module tree reaches more than " + std::to_string(kMaxVisits) + " values");
      const std::string path = prefix.empty() ? name : prefix + "." + name;
      if (const auto* tensor = std::get_if<at::Tensor>(&value)) add(path, *tensor);
      if (const auto* sub = std::get_if<std::shared_ptr<const ScriptModule>>(&value)) collect(**sub, path, depth + 1);
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ModelError(where_ + ": " + what); }

  void add(const std::string& path, const at::Tensor& tensor) {
    if (out_.size() >= kMaxTensorPaths)
      fail("the module holds more than " + std::to_string(kMaxTensorPaths) + " tensors (not a CLIP model)");
    // "a.b" as an attribute of the root and b of submodule a: jit would list both.
    if (!out_.emplace(path, tensor.contiguous()).second)
      fail("two tensors are named " + printable(path, 80) + " (a damaged archive?)");
  }

  const std::string& where_;
  StateDict& out_;
  size_t visits_ = 0;
};

}  // namespace

ScriptModule read_script_module(const std::filesystem::path& path, const std::string& where) {
  auto zip = detail::open_torch_zip(path, where);
  const std::string pickle = detail::read_zip_record(*zip, "data.pkl", where);
  const auto loader = [&](const std::string& key) { return detail::read_zip_record_bytes(*zip, "data/" + key, where); };
  return detail::unpickle_script_module(pickle, loader, where);
}

StateDict script_module_tensors(const ScriptModule& module, const std::string& where) {
  StateDict out;
  TensorCollector(where, out).collect(module, "", 0);
  return out;
}

// Constant tensors of traced graphs (constants.pkl) are not parameters or
// buffers, and named_parameters()/named_buffers() never listed them either.
StateDict read_torchscript(const std::filesystem::path& path) {
  const std::string where = "weights file " + path.string();
  return script_module_tensors(read_script_module(path, where), where);
}

}  // namespace r3m::clip
