#pragma once
// Internal: a pickle (protocol 2-5) reader for the subset torch.save writes
// for state dicts, including collections.OrderedDict, which libtorch 1.13's
// own unpickler rejects, and for the module objects of TorchScript archives.
#include <ATen/core/Tensor.h>

#include <functional>
#include <string>

#include "r3m/clip/script_module.h"
#include "r3m/clip/weights.h"

namespace r3m::clip::detail {

/// Bytes of the archive record "data/<key>" as a 1-D contiguous uint8 tensor
/// (the zip reader's buffer, not a copy; tensors are typed views of it);
/// throws when it is missing.
using RecordLoader = std::function<at::Tensor(const std::string& key)>;

/// Unpickles `pickle` (data.pkl) and returns every tensor it reaches through
/// dicts (keys joined with '.' below the top level, e.g. {"state_dict": {...}}
/// yields the inner names). `where` names the file in error messages.
StateDict unpickle_state_dict(const std::string& pickle, const RecordLoader& records, const std::string& where);

/// Unpickles the data.pkl of a TorchScript archive: a `__torch__.*` object
/// made by NEWOBJ and given its attribute dict by BUILD, nesting others.
/// `__torch__.*` globals are admitted here only, and only for NEWOBJ.
ScriptModule unpickle_script_module(const std::string& pickle, const RecordLoader& records, const std::string& where);

}  // namespace r3m::clip::detail
