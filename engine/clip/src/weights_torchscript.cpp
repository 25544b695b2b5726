// TorchScript archives (OpenAI's released .pt files): parameters and buffers
// of the scripted module, read through libtorch's own loader. Kept in its own
// file because torch/script.h is expensive to compile.
#include <torch/script.h>

#include "r3m/clip/weights.h"
#include "r3m/core/errors.h"
#include "r3m/core/printable.h"

namespace r3m::clip {

StateDict read_torchscript(const std::filesystem::path& path) {
  torch::jit::Module module;
  try {
    module = torch::jit::load(path.string(), torch::kCPU);
  } catch (const c10::Error& e) {
    throw ModelError("weights file " + path.string() + " is not a loadable TorchScript archive (" +
                     first_line(e.what_without_backtrace()) + ")");
  } catch (const std::exception& e) {  // the jit frontend's ErrorReport on damaged code/ records, std::out_of_range, ...
    throw ModelError("weights file " + path.string() + " is not a loadable TorchScript archive (" +
                     first_line(e.what()) + ")");
  }
  StateDict out;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) out[p.name] = p.value.detach().contiguous();
  for (const auto& b : module.named_buffers(/*recurse=*/true)) out[b.name] = b.value.detach().contiguous();
  return out;
}

}  // namespace r3m::clip
