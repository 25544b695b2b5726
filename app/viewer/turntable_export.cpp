#include "turntable_export.h"

#include <chrono>

#include "r3m/core/errors.h"
#include "r3m/render/gif.h"
#include "r3m/render/turntable.h"

namespace r3m::viewer {

namespace {
constexpr const char* kCancelled = "cancelled";
}  // namespace

TurntableExport::~TurntableExport() {
  cancel_ = true;
  if (job_.valid()) job_.wait();
}

void TurntableExport::start(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                            const std::filesystem::path& path, std::int64_t frames, int size) {
  if (active()) return;
  path_ = path;
  done_ = 0;
  total_ = frames;
  cancel_ = false;
  TurntableOptions options;  // as render --turntable N writes
  options.frames = frames;
  options.render.size = size;
  options.progress = [this](std::int64_t done) {
    done_ = done;
    if (hook_) hook_(done);
    return !cancel_;
  };
  // The tensors are shared, not copied: snapshots are immutable once published.
  job_ = std::async(std::launch::async, [=] {
    const at::Tensor images = turntable_frames(vertices, faces, colors, options);
    if (!images.defined() || cancel_) throw Error(kCancelled);
    write_gif(path, images);
  });
}

bool TurntableExport::finished(std::string* error, std::filesystem::path* path) {
  if (!job_.valid() || job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  *path = path_;
  try {
    job_.get();
    error->clear();
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return true;
}

}  // namespace r3m::viewer
