// libFuzzer harness for r3m::verify_zip_archive, the integrity check every
// torch.save / TorchScript / checkpoint archive passes before libtorch reads
// it. Contract: every file either verifies or throws ParseError with a
// one-line message; memory stays bounded by two small buffers whatever sizes
// the directory declares (no allocation of a declared size), and a verified
// archive's records all lie inside the file. Seeds: tests/data/fuzz_seeds/zip.
#include <cstdint>
#include <string_view>

#include "fuzz_util.h"
#include "r3m/core/errors.h"
#include "r3m/core/zip_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const r3m::fuzz::ScratchFile file("probe.zip");
  file.write(std::string_view(reinterpret_cast<const char*>(data), size));
  r3m::fuzz::succeeds_or_refuses<r3m::ParseError>([&] {
    const r3m::ZipCheck check = r3m::verify_zip_archive(file.path());
    if (check.bytes > size) r3m::fuzz::bug("verified more record bytes than the file holds");
  });
  return 0;
}
