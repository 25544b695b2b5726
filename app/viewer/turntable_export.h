#pragma once
/// The Export panel's "Turntable GIF" on a background thread: the viewer
/// keeps drawing while the frames render, shows their progress and can cancel.
/// The GIF appears complete or not at all (write_gif writes a temp file and renames it).
#include <ATen/core/Tensor.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <future>
#include <string>

namespace r3m::viewer {

class TurntableExport {
 public:
  /// Runs on the worker after each rendered chunk with the frames done (tests hold it there).
  using FrameHook = std::function<void(std::int64_t frames_done)>;

  ~TurntableExport();  ///< cancels a running export and waits for it

  /// Renders `frames` views of the mesh (vertices [n,3], faces, colors or
  /// undefined) at `size` pixels into `path`. Ignored while one is active.
  void start(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
             const std::filesystem::path& path, std::int64_t frames = 36, int size = 256);
  bool active() const { return job_.valid(); }
  /// Frames rendered so far and in all (the GIF is encoded once all are done).
  std::int64_t frames_done() const { return done_; }
  std::int64_t frames_total() const { return total_; }
  /// Asks the worker to stop after its current chunk; nothing is written.
  void cancel() { cancel_ = true; }
  /// True once, when a started export has ended; `error` is then "" (written),
  /// "cancelled" or the error line, and `path` the file it was for.
  bool finished(std::string* error, std::filesystem::path* path);
  void set_frame_hook(FrameHook hook) { hook_ = std::move(hook); }

 private:
  std::future<void> job_;
  std::filesystem::path path_;
  std::atomic<std::int64_t> done_{0}, total_{0};
  std::atomic<bool> cancel_{false};
  FrameHook hook_;
};

}  // namespace r3m::viewer
