// libtorch's zip reader (PyTorchStreamReader: zip records only, no pickles,
// no TorchScript) with its errors turned into one ModelError line.
#include "torch_zip.h"

#include <ATen/ATen.h>

#include "r3m/core/errors.h"
#include "r3m/core/printable.h"

namespace r3m::clip::detail {

std::unique_ptr<caffe2::serialize::PyTorchStreamReader> open_torch_zip(const std::filesystem::path& path,
                                                                       const std::string& where) {
  try {
    return std::make_unique<caffe2::serialize::PyTorchStreamReader>(path.string());
  } catch (const c10::Error& e) {
    throw ModelError(where + " is a damaged or truncated zip archive (" + first_line(e.what_without_backtrace()) + ")");
  } catch (const std::exception& e) {  // e.g. std::out_of_range for a version record past 2^64
    throw ModelError(where + " is a damaged or truncated zip archive (" + first_line(e.what()) + ")");
  }
}

namespace {

std::tuple<at::DataPtr, size_t> get_record(caffe2::serialize::PyTorchStreamReader& zip, const std::string& name,
                                           const std::string& where) {
  try {
    if (!zip.hasRecord(name)) throw ModelError(where + " has no record " + printable(name, 80));
    return zip.getRecord(name);
  } catch (const c10::Error& e) {
    throw ModelError(where + ": cannot read record " + printable(name, 80) + " (" +
                     first_line(e.what_without_backtrace()) + "); the file may be truncated");
  }
}

}  // namespace

std::string read_zip_record(caffe2::serialize::PyTorchStreamReader& zip, const std::string& name,
                            const std::string& where) {
  const auto [data, size] = get_record(zip, name, where);
  return std::string(static_cast<const char*>(data.get()), size);
}

at::Tensor read_zip_record_bytes(caffe2::serialize::PyTorchStreamReader& zip, const std::string& name,
                                 const std::string& where) {
  auto [data, size] = get_record(zip, name, where);
  if (size == 0) return at::empty({0}, at::kByte);
  void* bytes = data.get();
  auto owner = std::make_shared<at::DataPtr>(std::move(data));  // std::function deleters must be copyable
  return at::from_blob(bytes, {static_cast<int64_t>(size)}, [owner](void*) {}, at::kByte);
}

}  // namespace r3m::clip::detail
