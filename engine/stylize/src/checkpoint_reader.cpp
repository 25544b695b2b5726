// Checkpoint records through r3m's own TorchScript archive reader, and the
// Adam state that torch::optim::Adam::save wrote, restored through Adam's
// public state API instead of Adam::load (which needs an InputArchive, that
// is torch::jit::load).
#include "checkpoint_reader.h"

#include <ATen/ATen.h>
#include <torch/optim/adam.h>

#include <map>
#include <memory>

#include "r3m/core/errors.h"
#include "r3m/core/printable.h"
#include "r3m/core/zip_check.h"

namespace r3m::detail {

namespace fs = std::filesystem;

std::string shape_text(const at::Tensor& t) {
  std::string out = std::string(c10::toString(t.scalar_type())) + " [";
  for (int64_t d = 0; d < t.dim(); ++d) out += (d ? "," : "") + std::to_string(t.size(d));
  return out + "]";
}

CheckpointReader::CheckpointReader(const fs::path& path) : path_(path) {
  try {
    verify_zip_archive(path);  // libtorch's zip reader checks no CRCs
  } catch (const ParseError& e) {
    throw InputError("checkpoint " + std::string(e.what()) + "; start the run again without --resume");
  }
  try {
    root_ = clip::read_script_module(path, "checkpoint '" + path.string() + "'");
  } catch (const ModelError& e) {
    throw InputError(std::string(e.what()) + "; start the run again without --resume");
  }
  const std::int64_t format = tensor(checkpoint_key::kFormat, at::kLong, {1}).item<std::int64_t>();
  if (format != kCheckpointFormat) {
    fail("is format " + std::to_string(format) + " and this build reads format " + std::to_string(kCheckpointFormat) +
         " (another version of textr3mesh wrote it)");
  }
}

void CheckpointReader::fail(const std::string& what) const {
  throw InputError("checkpoint '" + path_.string() + "' " + what + "; start the run again without --resume");
}

const clip::ScriptValue& CheckpointReader::value(const clip::ScriptModule& in, const std::string& key,
                                                 const std::string& shown) const {
  const clip::ScriptValue* v = in.find(key);
  if (!v) fail("lacks the record '" + shown + "'");
  return *v;
}

at::Tensor CheckpointReader::tensor(const clip::ScriptModule& in, const std::string& key, const std::string& shown,
                                    at::ScalarType dtype, const std::vector<int64_t>& shape) const {
  const auto* t = std::get_if<at::Tensor>(&value(in, key, shown));
  bool ok = t && t->scalar_type() == dtype && t->dim() == static_cast<int64_t>(shape.size());
  for (size_t d = 0; ok && d < shape.size(); ++d) ok = shape[d] < 0 || t->size(static_cast<int64_t>(d)) == shape[d];
  if (!ok) fail("has '" + shown + "' of " + (t ? shape_text(*t) : "something that is not a tensor") + ", not a valid record");
  return t->contiguous();
}

std::string CheckpointReader::text(const clip::ScriptModule& in, const std::string& key,
                                   const std::string& shown) const {
  const auto* s = std::get_if<std::string>(&value(in, key, shown));
  if (!s) fail("has a '" + shown + "' record that is not text");
  return *s;
}

int64_t CheckpointReader::integer(const clip::ScriptModule& in, const std::string& key,
                                  const std::string& shown) const {
  const auto* i = std::get_if<int64_t>(&value(in, key, shown));
  if (!i) fail("has a '" + shown + "' record that is not an integer");
  return *i;
}

const clip::ScriptModule& CheckpointReader::module(const clip::ScriptModule& in, const std::string& key,
                                                   const std::string& shown) const {
  const auto* m = std::get_if<std::shared_ptr<const clip::ScriptModule>>(&value(in, key, shown));
  if (!m) fail("has a '" + shown + "' record that is not a group of records");
  return **m;
}

StylizeConfig CheckpointReader::config() const {
  try {
    return config_from_json(text(checkpoint_key::kConfig));
  } catch (const ConfigError& e) {
    fail(std::string("holds an invalid config (") + e.what() + ")");
  }
}

// ---------------------------------------------------------------------------
// Adam. Adam::save (libtorch 1.5 and later) writes
//   pytorch_version: "1.5.0"
//   state.<key>: step (int), exp_avg, exp_avg_sq, max_exp_avg_sq (amsgrad only)
//   param_groups."param_groups/size", ."param_groups/<i>"."params/size",
//   ."param_groups/<i>"."params/<j>": <key>, ."param_groups/<i>".options
// where <key> is the address of the saving process's j-th parameter: only the
// params/<j> order ties a state to a parameter of this optimizer.
// ---------------------------------------------------------------------------

namespace {

using torch::optim::AdamParamState;

void check_count(const CheckpointReader& reader, const clip::ScriptModule& in, const std::string& key,
                 const std::string& shown, size_t expected) {
  const int64_t n = reader.tensor(in, key, shown, at::kLong, {}).item<int64_t>();
  if (n != static_cast<int64_t>(expected))
    reader.fail("has '" + shown + "' = " + std::to_string(n) + " where this optimizer has " +
                std::to_string(expected) + " (a checkpoint of another model?)");
}

// A moment of one parameter: its shape and dtype, finite, in its own storage
// (Adam updates it in place; the pickle may point two tensors at one storage).
at::Tensor moment(const CheckpointReader& reader, const clip::ScriptModule& saved, const std::string& name,
                  const std::string& shown, const at::Tensor& param) {
  const std::string where = shown + "." + name;
  const at::Tensor t = reader.tensor(saved, name, where, param.scalar_type(), param.sizes().vec());
  if (!at::isfinite(t).all().item<bool>()) reader.fail("has NaN or infinite values in '" + where + "'");
  if (name != "exp_avg" && (t < 0).any().item<bool>()) reader.fail("has negative second moments in '" + where + "'");
  return t.clone();
}

std::unique_ptr<AdamParamState> param_state(const CheckpointReader& reader, const clip::ScriptModule& states,
                                            const std::string& key, const at::Tensor& param) {
  const std::string shown = "adam.state." + printable(key, 40);
  const clip::ScriptModule& saved = reader.module(states, key, shown);
  auto state = std::make_unique<AdamParamState>();
  const int64_t step = reader.integer(saved, "step", shown + ".step");
  if (step < 0) reader.fail("has a negative step count in '" + shown + ".step'");
  state->step(step);
  state->exp_avg(moment(reader, saved, "exp_avg", shown, param));
  state->exp_avg_sq(moment(reader, saved, "exp_avg_sq", shown, param));
  if (saved.find("max_exp_avg_sq")) state->max_exp_avg_sq(moment(reader, saved, "max_exp_avg_sq", shown, param));
  return state;
}

}  // namespace

void restore_adam(const CheckpointReader& reader, torch::optim::Adam& adam) {
  const clip::ScriptModule& saved = reader.module(reader.root(), checkpoint_key::kAdam, checkpoint_key::kAdam);
  if (reader.text(saved, "pytorch_version", "adam.pytorch_version") != "1.5.0")
    reader.fail("has an optimizer state in a layout other than libtorch's (pytorch_version 1.5.0)");
  const clip::ScriptModule& states = reader.module(saved, "state", "adam.state");
  const clip::ScriptModule& groups = reader.module(saved, "param_groups", "adam.param_groups");
  const auto& ours = adam.param_groups();
  check_count(reader, groups, "param_groups/size", "adam.param_groups.param_groups/size", ours.size());
  // All parameters are read before any is installed: a refusal changes nothing.
  std::map<std::string, std::unique_ptr<AdamParamState>> restored;
  for (size_t g = 0; g < ours.size(); ++g) {
    const std::string group_key = "param_groups/" + std::to_string(g);
    const std::string group_shown = "adam.param_groups." + group_key;
    const clip::ScriptModule& group = reader.module(groups, group_key, group_shown);
    const std::vector<at::Tensor>& params = ours[g].params();
    check_count(reader, group, "params/size", group_shown + ".params/size", params.size());
    for (size_t j = 0; j < params.size(); ++j) {
      const std::string param_key = "params/" + std::to_string(j);
      const std::string key = reader.text(group, param_key, group_shown + "." + param_key);
      if (!states.find(key)) continue;  // a parameter never stepped has no state yet
      restored[c10::guts::to_string(params[j].unsafeGetTensorImpl())] = param_state(reader, states, key, params[j]);
    }
  }
  for (auto& [key, state] : restored) adam.state()[key] = std::move(state);
}

}  // namespace r3m::detail
