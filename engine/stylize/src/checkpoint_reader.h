#pragma once
// Internal: checkpoint.pt (a torch::serialize::OutputArchive zip) read as
// data through r3m::clip::read_script_module, never torch::jit::load: its
// code/ records are not compiled. Every missing key, wrong dtype or shape is
// one InputError naming the file and the record.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "r3m/clip/script_module.h"
#include "r3m/stylize/config.h"

namespace torch::optim {
class Adam;
}

namespace r3m::detail {

/// The checkpoint's format, written as "format" and checked on reading.
inline constexpr std::int64_t kCheckpointFormat = 1;

/// checkpoint.pt's top-level records: the one list the writer
/// (Session::save_checkpoint) and the reader share. Records added since
/// format 1 began (creases, spacing, push, first_added_id) are optional.
namespace checkpoint_key {
inline constexpr char kFormat[] = "format";                       ///< [1] int64: kCheckpointFormat
inline constexpr char kConfig[] = "config";                       ///< config.json's text
inline constexpr char kHistory[] = "history";                     ///< log.jsonl's text (iterations and events)
inline constexpr char kTransform[] = "transform";                 ///< [4] float: the input's centre and scale
inline constexpr char kMeshVertices[] = "mesh.vertices";          ///< [n,3] float: the base mesh M
inline constexpr char kMeshFaces[] = "mesh.faces";                ///< [m,3] int64
inline constexpr char kMeshIds[] = "mesh.ids";                    ///< [n] int64 stable vertex ids
inline constexpr char kMeshNextId[] = "mesh.next_id";             ///< [1] int64
inline constexpr char kAdam[] = "adam";                           ///< torch::optim::Adam::save's records
inline constexpr char kPriorIds[] = "prior.ids";                  ///< [k] int64: the density prior's edges
inline constexpr char kPriorLengths[] = "prior.lengths";          ///< [k] float
inline constexpr char kCreases[] = "creases";                     ///< [c,2] int64 vertex id pairs
inline constexpr char kSpacingIds[] = "spacing.ids";              ///< [s] int64: the input's spacing
inline constexpr char kSpacingLengths[] = "spacing.lengths";      ///< [s] float
inline constexpr char kPushIds[] = "push.ids";                    ///< [p] int64: the push's running moments
inline constexpr char kPushFirst[] = "push.first";                ///< [p,3] float
inline constexpr char kPushSecond[] = "push.second";              ///< [p] float
inline constexpr char kFirstAddedId[] = "remesh.first_added_id";  ///< [1] int64: the first id a remesh pass added
inline constexpr char kState[] = "state";  ///< [5] double: iteration, lr scale, has prior, input vertices, input edges
inline constexpr char kNsfPrefix[] = "nsf.";  ///< + each style-field tensor's name
}  // namespace checkpoint_key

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
