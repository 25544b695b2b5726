// libFuzzer harness for the pickle reader of torch.save weights
// (engine/clip/src/pickle_reader.cpp) on data.pkl bytes alone, in memory.
// Storage records "data/<key>" exist for keys "0".."15" and hold 4 KiB of
// zeros; other keys are missing. Contract: every input either yields
// a state dict of defined tensors or throws ModelError with a one-line
// message; objects, memo, nesting and tensor sizes stay bounded (no crash,
// hang or allocation of what the pickle declares). Seeds:
// tests/data/fuzz_seeds/pickle.
#include <ATen/ATen.h>

#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "pickle_reader.h"
#include "r3m/core/errors.h"
#include "r3m/core/printable.h"

namespace {

at::Tensor record(const std::string& key) {
  if (key.empty() || key.size() > 2 || key.find_first_not_of("0123456789") != std::string::npos || std::stoi(key) > 15)
    throw r3m::ModelError("fuzz archive has no record data/" + r3m::printable(key, 80));  // as torch_zip.cpp does
  return at::zeros({4096}, at::kByte);  // zeros: a valid value of every dtype
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string pickle(reinterpret_cast<const char*>(data), size);
  r3m::fuzz::succeeds_or_refuses<r3m::ModelError>([&] {
    const r3m::clip::StateDict dict = r3m::clip::detail::unpickle_state_dict(pickle, record, "fuzz");
    for (const auto& [name, tensor] : dict) {
      if (!tensor.defined()) r3m::fuzz::bug("undefined tensor", name);
      if (!tensor.is_contiguous()) r3m::fuzz::bug("non-contiguous tensor", name);
    }
  });
  return 0;
}
