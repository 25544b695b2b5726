// libFuzzer harness for the safetensors reader (engine/clip/src/safetensors.cpp)
// and the Hugging Face name mapping (from_hf_clip), directly and through
// load_weights. The input is the file, or "R3MST\n" + header JSON + '\0' +
// data, for which the harness writes the 8-byte header length (so that
// mutations of the JSON are not all refused for a wrong length). Contract:
// every input either loads or throws ModelError with a one-line message; no
// declared shape or offset is allocated before it is checked against the
// file. Seeds: tests/data/fuzz_seeds/safetensors.
#include <ATen/ATen.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_util.h"
#include "r3m/clip/weights.h"
#include "r3m/core/errors.h"

namespace {

constexpr std::string_view kHeaderMagic = "R3MST\n";

std::string file_bytes(std::string_view input) {
  if (input.substr(0, kHeaderMagic.size()) != kHeaderMagic) return std::string(input);
  input.remove_prefix(kHeaderMagic.size());
  const size_t end = std::min(input.find('\0'), input.size());
  std::string out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((uint64_t{end} >> (8 * i)) & 0xFF));
  out.append(input.substr(0, end));
  if (end < input.size()) out.append(input.substr(end + 1));
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const r3m::fuzz::ScratchFile file("weights.safetensors");
  file.write(file_bytes(std::string_view(reinterpret_cast<const char*>(data), size)));
  r3m::fuzz::succeeds_or_refuses<r3m::ModelError>([&] {
    const r3m::clip::StateDict stored = r3m::clip::read_safetensors(file.path());
    r3m::clip::from_hf_clip(stored);
  });
  r3m::fuzz::succeeds_or_refuses<r3m::ModelError>([&] { r3m::clip::load_weights(file.path()); });
  return 0;
}
