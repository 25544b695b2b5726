#include "log_buffer.h"

namespace r3m::viewer {

void LogBuffer::add(LogLevel level, std::string text) {
  std::lock_guard<std::mutex> lock(mutex_);
  lines_.push_back({level, std::move(text)});
  if (lines_.size() > capacity_) lines_.pop_front();
  ++version_;
}

std::vector<LogLine> LogBuffer::lines() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {lines_.begin(), lines_.end()};
}

std::size_t LogBuffer::version() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return version_;
}

void LogBuffer::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  lines_.clear();
  ++version_;
}

}  // namespace r3m::viewer
