// libFuzzer harness for r3m::clip::load_weights, the CLIP weight loader as
// the CLI calls it: content sniffing, the zip CRC check, torch.save archives
// (pickle reader), TorchScript archives (the same reader on module pickles) and
// safetensors, then the NaN/inf check. The input is the file, or a
// record-mode listing (zip_records.h) that is zipped with valid CRCs so that
// mutations reach the pickle and TorchScript readers. Contract: every input
// either loads or throws ModelError with a one-line message; nothing else
// (a crash, another exception such as c10::Error, a hang, more than 1 GiB) is
// acceptable. Seeds: tests/data/fuzz_seeds/weights.
#include <ATen/ATen.h>

#include <cstdint>
#include <string_view>

#include "fuzz_util.h"
#include "r3m/clip/weights.h"
#include "r3m/core/errors.h"
#include "zip_records.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const r3m::fuzz::ScratchFile file("weights.pt");
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (!r3m::fuzz::write_archive_input(file, bytes)) return -1;
  r3m::fuzz::succeeds_or_refuses<r3m::ModelError>([&] {
    const r3m::clip::LoadedWeights weights = r3m::clip::load_weights(file.path());
    for (const auto& [name, tensor] : weights.tensors)
      if (!tensor.defined()) r3m::fuzz::bug("undefined tensor", name);
  });
  return 0;
}
