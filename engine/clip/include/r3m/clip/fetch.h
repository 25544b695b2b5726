#pragma once
/// Downloading OpenAI's released CLIP weights and the BPE vocabulary into the
/// user's cache: resumable (HTTP Range on a .part file), verified by sha256,
/// renamed into place only when complete.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m::clip {

/// A download that failed: no network, HTTP error, checksum mismatch.
class DownloadError : public Error {
 public:
  using Error::Error;
};

/// One downloadable file.
struct RemoteFile {
  std::string url;        ///< http(s) URL
  std::string sha256;     ///< expected lowercase hex digest
  std::string file_name;  ///< name in the cache folder
};

/// A model the fetcher knows ("ViT-B/32", ...): its weights file.
struct KnownModel {
  std::string name;   ///< the reference's model name
  RemoteFile weights; ///< OpenAI TorchScript archive (sha256 in the URL path)
};

/// The ViT models of OpenAI's release (ResNets are not supported by the model).
const std::vector<KnownModel>& known_models();

/// CLIP's vocabulary file bpe_simple_vocab_16e6.txt.gz.
const RemoteFile& vocab_file();

/// $XDG_CACHE_HOME/textr3mesh, else $HOME/.cache/textr3mesh.
std::filesystem::path default_cache_dir();

/// `given`, or the vocabulary in the fetch-model cache when it is empty.
std::filesystem::path vocab_path(const std::string& given);

/// Progress of one file: bytes present so far and the total (0 if unknown).
using ProgressFn = std::function<void(const std::string& file_name, uint64_t done, uint64_t total)>;

/// Options of a download.
struct FetchOptions {
  std::filesystem::path cache_dir;  ///< target folder; empty = default_cache_dir()
  ProgressFn progress;              ///< called as bytes arrive; may be empty
  long connect_timeout_s = 10;      ///< give up connecting after this long (offline fails fast)
  long low_speed_timeout_s = 60;    ///< abort when under 1 KiB/s for this long
};

/// Downloads `file` into options.cache_dir unless a verified copy is there.
/// Resumes from "<name>.part"; verifies sha256 before renaming. Returns the path.
/// Throws DownloadError (network, HTTP status, checksum) or FileAccessError.
std::filesystem::path download_verified(const RemoteFile& file, const FetchOptions& options);

/// Paths of a fetched model.
struct FetchedModel {
  std::filesystem::path weights;  ///< the TorchScript archive
  std::filesystem::path vocab;    ///< bpe_simple_vocab_16e6.txt.gz
};

/// Fetches a known model and the vocabulary. Throws ConfigError for an
/// unknown name (listing the known ones) and download errors as above.
FetchedModel fetch_model(const std::string& name, const FetchOptions& options = {});

/// Lowercase hex sha256 of a file's contents.
std::string sha256_file(const std::filesystem::path& path);

/// Lowercase hex sha256 of bytes.
std::string sha256_hex(const std::string& bytes);

}  // namespace r3m::clip
