// libFuzzer harness for checkpoint reading (engine/stylize/src/session.cpp:
// CheckpointReader, Session::checkpoint_config, Session::resume). The input
// is checkpoint.pt, or a record-mode listing (zip_records.h) that is zipped
// with valid CRCs so that mutations reach the archive's pickle reader and the
// record checks. Contract: every input either resumes (a session whose
// snapshot holds a finite mesh with faces inside its vertices) or throws
// InputError with a one-line message; no other exception (c10::Error,
// std::out_of_range, ...), crash, assert, hang or allocation over 1 GiB.
// Seeds: tests/data/fuzz_seeds/checkpoint.
#include <ATen/ATen.h>

#include <cstdint>
#include <string_view>

#include "fuzz_util.h"
#include "r3m/core/errors.h"
#include "r3m/stylize/session.h"
#include "zip_records.h"

namespace {

// resume() only stores the guidance; no iteration runs here.
class NoGuidance : public r3m::Guidance {
 public:
  at::Tensor loss(const r3m::RenderSet&) override { return at::zeros({}); }
  std::string describe() const override { return "none"; }
};

void check(const r3m::Session& session) {
  const auto snap = session.snapshot();
  if (!snap || session.iteration() < 0) r3m::fuzz::bug("resumed session without a snapshot");
  if (!at::isfinite(snap->vertices).all().item<bool>()) r3m::fuzz::bug("resumed mesh is not finite");
  if (snap->faces.numel() > 0 && (snap->faces.min().item<int64_t>() < 0 ||
                                  snap->faces.max().item<int64_t>() >= snap->vertices.size(0)))
    r3m::fuzz::bug("resumed faces reach outside the vertices");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const r3m::fuzz::ScratchFile file("checkpoint.pt");
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (!r3m::fuzz::write_archive_input(file, bytes)) return -1;
  const bool has_config =
      r3m::fuzz::succeeds_or_refuses<r3m::InputError>([&] { r3m::Session::checkpoint_config(file.path()); });
  const bool resumed = r3m::fuzz::succeeds_or_refuses<r3m::InputError>(
      [&] { check(*r3m::Session::resume(file.path(), std::make_unique<NoGuidance>())); });
  if (resumed && !has_config) r3m::fuzz::bug("resumed a checkpoint whose config cannot be read");
  return 0;
}
