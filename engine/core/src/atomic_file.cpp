#include "r3m/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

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
void sync_file(const fs::path& path, const fs::path& target) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  const int synced = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (synced != 0 && err != EINVAL)  // EINVAL: a file system without fsync
    throw FileAccessError("writing '" + target.string() + "' failed: " + std::strerror(err));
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
    {
      std::ofstream out(temp, std::ios::binary | std::ios::trunc);
      if (!out) {
        throw FileAccessError("cannot write '" + path.string() + "': permission denied or disk full");
      }
      write(out);
      out.close();  // close() flushes; a full disk can show up only here
      if (!out)
        throw FileAccessError("writing '" + path.string() + "' failed (disk full?); the previous file is intact");
    }
    sync_file(temp, path);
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
