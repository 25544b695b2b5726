#pragma once
// Internal: the zip archives torch writes (torch.save files, TorchScript
// archives, checkpoints), read through libtorch's PyTorchStreamReader, which
// only reads zip records. Errors are ModelError lines starting with `where`.
#include <ATen/core/Tensor.h>
#include <caffe2/serialize/inline_container.h>

#include <filesystem>
#include <memory>
#include <string>

namespace r3m::clip::detail {

/// Opens the archive; a damaged or truncated zip is a ModelError.
std::unique_ptr<caffe2::serialize::PyTorchStreamReader> open_torch_zip(const std::filesystem::path& path,
                                                                       const std::string& where);

/// The bytes of record `name` (below the archive's top folder, e.g. "data.pkl").
std::string read_zip_record(caffe2::serialize::PyTorchStreamReader& zip, const std::string& name,
                            const std::string& where);

/// The same bytes as a 1-D uint8 tensor that owns the reader's buffer (no copy).
at::Tensor read_zip_record_bytes(caffe2::serialize::PyTorchStreamReader& zip, const std::string& name,
                                 const std::string& where);

}  // namespace r3m::clip::detail
