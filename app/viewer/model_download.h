#pragma once
/// The viewer's "Download CLIP" button: textr3mesh-cli fetch-model on a
/// background thread, with progress for a bar.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <future>
#include <mutex>
#include <string>

namespace r3m::viewer {

class ModelDownload {
 public:
  ~ModelDownload();
  /// Starts fetching `model` (e.g. "ViT-B/32") into `cache_dir` ("" = default).
  void start(const std::string& model, const std::filesystem::path& cache_dir = {});
  bool active() const;
  /// Fraction in [0,1] of the current file (negative when the size is unknown).
  float progress() const;
  std::string status() const;  ///< "weights 120/338 MB", or the error
  /// True once, when a started job has ended; then `error` is "" on success,
  /// else the error line, and the job is cleared.
  bool finished(std::string* error);

 private:
  std::future<void> job_;
  std::atomic<std::uint64_t> done_{0}, total_{0};
  mutable std::mutex mutex_;
  std::string file_;
};

}  // namespace r3m::viewer
