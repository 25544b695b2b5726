#include "model_download.h"

#include <cstdio>

#include "r3m/clip/fetch.h"

namespace r3m::viewer {

ModelDownload::~ModelDownload() {
  if (job_.valid()) job_.wait();  // libcurl gives up on its own timeouts
}

void ModelDownload::start(const std::string& model, const std::filesystem::path& cache_dir) {
  if (active()) return;
  done_ = 0;
  total_ = 0;
  job_ = std::async(std::launch::async, [this, model, cache_dir] {
    clip::FetchOptions options;
    options.cache_dir = cache_dir;
    options.progress = [this](const std::string& file, std::uint64_t done, std::uint64_t total) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        file_ = file;
      }
      done_ = done;
      total_ = total;
    };
    clip::fetch_model(model, options);
  });
}

bool ModelDownload::active() const {
  return job_.valid() && job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready;
}

float ModelDownload::progress() const {
  const std::uint64_t total = total_;
  return total == 0 ? -1.0f : static_cast<float>(done_) / static_cast<float>(total);
}

std::string ModelDownload::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  char line[256];
  std::snprintf(line, sizeof line, "%s  %.1f / %.1f MB", file_.c_str(), done_ / 1e6, total_ / 1e6);
  return line;
}

bool ModelDownload::finished(std::string* error) {
  if (!job_.valid() || active()) return false;
  try {
    job_.get();
    if (error) error->clear();
  } catch (const std::exception& e) {
    if (error) *error = e.what();
  }
  return true;
}

}  // namespace r3m::viewer
