#pragma once
/// TorchScript archives read as data, without libtorch's JIT: OpenAI's
/// released CLIP .pt files and torch::serialize::OutputArchive files (run
/// checkpoints) pickle one module object in data.pkl, whose attributes are
/// tensors (records data/<key>), submodules and plain values. Only data.pkl
/// and data/ are read: code/ (TorchScript source) is never compiled, and the
/// classes it names become inert attribute containers, never callables.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <variant>

#include "r3m/clip/weights.h"

namespace r3m::clip {

struct ScriptModule;

/// One attribute value. std::monostate stands for None and for the values
/// whose content is not kept (tuples, lists, dicts, e.g. Adam's betas).
using ScriptValue =
    std::variant<std::monostate, bool, int64_t, double, std::string, at::Tensor, std::shared_ptr<const ScriptModule>>;

/// A `__torch__.*` object: its class name and its attributes as stored.
struct ScriptModule {
  std::string type;                              ///< e.g. "__torch__.Module", "__torch__.___torch_mangle_3.Module"
  std::map<std::string, ScriptValue> attributes;  ///< by name; submodules are ScriptModule values

  /// The attribute `name`, or nullptr.
  const ScriptValue* find(const std::string& name) const {
    const auto it = attributes.find(name);
    return it == attributes.end() ? nullptr : &it->second;
  }
};

/// Reads the module object of a TorchScript archive. The zip's CRCs are not
/// checked here (verify_zip_archive first). Throws ModelError, one line
/// starting with `where` (e.g. "weights file x.pt"): a damaged or truncated
/// zip, no data.pkl, a pickle outside the subset TorchScript writes, a class
/// with custom state, a cycle, more than 64 levels of nesting.
ScriptModule read_script_module(const std::filesystem::path& path, const std::string& where);

/// Every tensor attribute of `module` and of its submodules under dotted
/// names ("visual.conv1.weight"): what named_parameters() and named_buffers()
/// of the loaded module give, plus any plain tensor attribute (the pickle
/// does not say which is which; code/ does). Throws ModelError prefixed with
/// `where` when two tensors get one name or the tree is too large.
StateDict script_module_tensors(const ScriptModule& module, const std::string& where);

}  // namespace r3m::clip
