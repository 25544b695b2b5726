#include "r3m/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <random>

#include <ext/stdio_filebuf.h>

#include "r3m/core/errors.h"

namespace r3m {
namespace fs = std::filesystem;

namespace {

constexpr const char* kTempMarker = ".tmp-";

fs::path temporary_sibling(const fs::path& path) {
  std::random_device entropy;
  const auto tag = std::to_string(entropy()) + std::to_string(::getpid());
  return path.parent_path() / ("." + path.filename().string() + kTempMarker + tag);
}

// ".<name>.tmp-<digits>", exactly what temporary_sibling makes.
bool is_our_temporary(const std::string& name) {
  const std::size_t marker = name.rfind(kTempMarker);
  if (name.size() < 2 || name[0] != '.' || marker == std::string::npos || marker < 2) return false;
  const std::string tag = name.substr(marker + std::strlen(kTempMarker));
  return !tag.empty() && std::all_of(tag.begin(), tag.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The rename is only durable once the data is on disk; on file systems that
// allocate late (ext4, xfs, NFS) a full disk is reported here, not by write().
void sync_fd(int fd, const fs::path& target) {
  if (::fsync(fd) != 0 && errno != EINVAL)  // EINVAL: a file system without fsync
    throw FileAccessError("writing '" + target.string() + "' failed: " + std::strerror(errno));
}

// Runs `write` on a stream over `fd`, then flushes, syncs and closes it.
void write_through_fd(int fd, const fs::path& target, const std::function<void(std::ostream&)>& write) {
  __gnu_cxx::stdio_filebuf<char> buffer(fd, std::ios::out | std::ios::binary);  // owns fd from here
  std::ostream out(&buffer);
  write(out);
  out.flush();  // a full disk can show up only here
  if (!out) throw FileAccessError("writing '" + target.string() + "' failed (disk full?); the previous file is intact");
  sync_fd(fd, target);
  if (buffer.close() == nullptr) throw FileAccessError("writing '" + target.string() + "' failed on close");
}

// Linux: an unnamed file in the folder (O_TMPFILE) that gets a name only once
// complete, so a writer killed mid-write leaves nothing behind. Needs
// /proc/self/fd to link it without privileges; -1 where either is missing.
int open_unnamed(const fs::path& folder) {
  if (::access("/proc/self/fd", X_OK) != 0) return -1;
  return ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
}

void link_unnamed(int fd, const fs::path& name, const fs::path& target) {
  const std::string self = "/proc/self/fd/" + std::to_string(fd);
  if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) != 0)
    throw FileAccessError("cannot write '" + target.string() + "': " + std::strerror(errno));
}

// The complete file under the temporary name `temp`, from an unnamed file
// where the system has them, else written there directly.
void write_temporary(const fs::path& folder, const fs::path& temp, const fs::path& target,
                     const std::function<void(std::ostream&)>& write) {
  const int unnamed = open_unnamed(folder);
  if (unnamed >= 0) {
    const int keep = ::dup(unnamed);  // the stream closes its own copy
    if (keep < 0) throw FileAccessError("cannot write '" + target.string() + "': " + std::strerror(errno));
    try {
      write_through_fd(unnamed, target, write);
      link_unnamed(keep, temp, target);
    } catch (...) {
      ::close(keep);
      throw;
    }
    ::close(keep);
    return;
  }
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw FileAccessError("cannot write '" + target.string() + "': permission denied or disk full");
  write_through_fd(fd, target, write);
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw FileAccessError("cannot write '" + path.string() + "': folder '" + folder.string() +
                          "' does not exist; create it first");
  }
  if (fs::is_directory(path, ec)) {
    throw NotAFileError("cannot write '" + path.string() + "': it is a directory; give a file name");
  }
  const fs::path temp = temporary_sibling(path);
  try {
    write_temporary(folder, temp, path, write);
    fs::rename(temp, path);
  } catch (const fs::filesystem_error& e) {
    fs::remove(temp, ec);
    throw FileAccessError("cannot write '" + path.string() + "': " + e.code().message());
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

std::size_t remove_stale_temporaries(const fs::path& folder) {
  std::error_code ec;
  std::size_t removed = 0;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (is_our_temporary(entry.path().filename().string()) && entry.is_regular_file(ec) && fs::remove(entry.path(), ec))
      ++removed;
  }
  return removed;
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  write_file_atomically(path, [content](std::ostream& out) {
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

}  // namespace r3m
