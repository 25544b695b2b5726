#pragma once
// Shared by the harnesses: the contract check every one of them makes (an
// allowed, typed exception with a one-line message, or success) and a scratch
// file for the readers that only take a path.
#include <cxxabi.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <typeinfo>

#include "../common/temp_dir.h"

namespace r3m::fuzz {

/// Reports a broken contract and aborts: libFuzzer saves the input as a crash.
[[noreturn]] inline void bug(std::string_view what, std::string_view detail = {}) {
  std::fprintf(stderr, "\n==r3m-fuzz== contract broken: %.*s: %.*s\n", static_cast<int>(what.size()), what.data(),
               static_cast<int>(detail.size()), detail.data());
  std::abort();
}

inline std::string type_name(const std::exception& e) {
  int status = 0;
  std::unique_ptr<char, decltype(&std::free)> name(abi::__cxa_demangle(typeid(e).name(), nullptr, nullptr, &status),
                                                   &std::free);
  return status == 0 && name ? name.get() : typeid(e).name();
}

/// A user-facing message is one non-empty line.
inline void require_one_line(const std::exception& e) {
  const std::string_view message = e.what();
  if (message.empty()) bug("empty message from " + type_name(e));
  if (message.find_first_of("\n\r") != std::string_view::npos) bug("multi-line message from " + type_name(e), message);
}

/// R3M_FUZZ_VERBOSE=1 prints each refusal (to see what a seed or an
/// artifact does: r3m_fuzz_weights FILE).
inline bool verbose() {
  static const bool on = std::getenv("R3M_FUZZ_VERBOSE") != nullptr;
  return on;
}

/// For succeeds_or_refuses<Never>: no exception is allowed at all.
struct Never : std::exception {};

/// Runs `f`: returns true when it succeeds, false when it throws `Allowed`
/// with a one-line message; any other exception is a bug.
template <typename Allowed, typename F>
bool succeeds_or_refuses(F&& f) {
  try {
    f();
    if (verbose()) std::fprintf(stderr, "==r3m-fuzz== accepted\n");
    return true;
  } catch (const Allowed& e) {
    require_one_line(e);
    if (verbose()) std::fprintf(stderr, "==r3m-fuzz== refused: %s\n", e.what());
    return false;
  } catch (const std::exception& e) {
    bug("unexpected " + type_name(e), e.what());
  } catch (...) {
    bug("an exception that is not a std::exception");
  }
}

/// One file per process in a scratch folder under $TMPDIR (scripts/fuzz.sh
/// points it at /dev/shm when it can), rewritten for every input, removed at exit.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& name) : path_(folder_ / name) {}

  const std::filesystem::path& path() const { return path_; }

  const std::filesystem::path& write(std::string_view bytes) const {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) bug("cannot write the scratch file", path_.string());
    return path_;
  }

 private:
  testing::TempDir folder_;  // before path_, which is built from it
  std::filesystem::path path_;
};

}  // namespace r3m::fuzz
