#pragma once
/// Integrity check of the zip archives libtorch reads (torch.save weights,
/// TorchScript models, checkpoints). libtorch's own reader is built without
/// CRC checks, so a flipped bit in a tensor record would load silently.
#include <cstdint>
#include <filesystem>
#include <string>

namespace r3m {

/// What verify_zip_archive checked.
struct ZipCheck {
  std::uint64_t records = 0;  ///< entries in the central directory
  std::uint64_t bytes = 0;    ///< stored bytes whose CRC-32 matched
};

/// Walks the central directory (zip64 included) of `path` and checks every
/// record before anything is allocated for it: its name is a plain relative
/// path (no "..", no leading '/'), it is stored or deflated (TorchScript
/// deflates its code/ records), its bytes lie inside the file, and their
/// CRC-32 matches the directory (deflated records are inflated in chunks, never
/// past their declared size). Records named *.pkl / *.debug_pkl, which
/// libtorch's own unpickler reads, are scanned too: no item may declare more
/// bytes than the record has left, and memo indices come in order (libtorch
/// allocates what they declare before reading). Memory use is two small
/// buffers plus the pickle records. Throws ParseError naming the file and the
/// record ("record archive/data/3 fails its CRC check: the file is damaged").
ZipCheck verify_zip_archive(const std::filesystem::path& path);

}  // namespace r3m
