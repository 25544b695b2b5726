#pragma once
/// The Log panel's lines: written by the UI thread, the Session worker and
/// download threads, read by the UI each frame.
#include <cstddef>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

namespace r3m::viewer {

enum class LogLevel { Info, Warning, Error };

struct LogLine {
  LogLevel level = LogLevel::Info;
  std::string text;
};

class LogBuffer {
 public:
  explicit LogBuffer(std::size_t capacity = 2000) : capacity_(capacity) {}
  void add(LogLevel level, std::string text);
  void info(std::string text) { add(LogLevel::Info, std::move(text)); }
  void warning(std::string text) { add(LogLevel::Warning, std::move(text)); }
  void error(std::string text) { add(LogLevel::Error, std::move(text)); }
  /// A copy of the lines, oldest first.
  std::vector<LogLine> lines() const;
  /// Increases with every add (the panel scrolls down when it changes).
  std::size_t version() const;
  void clear();

 private:
  mutable std::mutex mutex_;
  std::deque<LogLine> lines_;
  std::size_t capacity_, version_ = 0;
};

}  // namespace r3m::viewer
