#pragma once
// Internal: checkpoint.pt (a torch::serialize::OutputArchive zip) read as
// data through r3m::clip::read_script_module, never torch::jit::load: its
// code/ records are not compiled. Every missing key, wrong dtype or shape is
// one InputError naming the file and the record.
#include <ATen/core/Tensor.h>

#include <filesystem>
#include <string>
#include <vector>

#include "r3m/clip/script_module.h"
#include "r3m/stylize/config.h"

namespace torch::optim {
class Adam;
}

namespace r3m::detail {

/// "Float [2,3]": a tensor's dtype and shape for messages.
std::string shape_text(const at::Tensor& t);

class CheckpointReader {
 public:
  /// CRC-checks and reads the archive's records.
  explicit CheckpointReader(const std::filesystem::path& path);

  [[noreturn]] void fail(const std::string& what) const;

  /// The archive's top-level records (OutputArchive::write keys).
  const clip::ScriptModule& root() const { return root_; }

  /// Record `key` of `in` (the root by default); `shown` names it in messages
  /// ("adam.state.0x61.exp_avg"). `shape` entries of -1 accept any size.
  at::Tensor tensor(const std::string& key, at::ScalarType dtype, const std::vector<int64_t>& shape) const {
    return tensor(root_, key, key, dtype, shape);
  }
  at::Tensor tensor(const clip::ScriptModule& in, const std::string& key, const std::string& shown,
                    at::ScalarType dtype, const std::vector<int64_t>& shape) const;
  std::string text(const std::string& key) const { return text(root_, key, key); }
  std::string text(const clip::ScriptModule& in, const std::string& key, const std::string& shown) const;
  int64_t integer(const clip::ScriptModule& in, const std::string& key, const std::string& shown) const;
  const clip::ScriptModule& module(const clip::ScriptModule& in, const std::string& key,
                                   const std::string& shown) const;

  StylizeConfig config() const;

 private:
  const clip::ScriptValue& value(const clip::ScriptModule& in, const std::string& key, const std::string& shown) const;

  std::filesystem::path path_;
  clip::ScriptModule root_;
};

/// Restores what torch::optim::Adam::save wrote under "adam" into `adam`'s
/// per-parameter state (exp_avg, exp_avg_sq, max_exp_avg_sq, step), each
/// tensor checked against its parameter's shape and dtype and for finiteness.
/// The options (lr, betas, ...) are not read: they follow from the run's
/// config, and the learning rate is set before every step.
void restore_adam(const CheckpointReader& reader, torch::optim::Adam& adam);

}  // namespace r3m::detail
