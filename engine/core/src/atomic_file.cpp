#include "r3m/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <random>

#include "r3m/core/errors.h"

namespace r3m {
namespace fs = std::filesystem;

namespace {

fs::path temporary_sibling(const fs::path& path) {
  std::random_device entropy;
  const auto tag = std::to_string(entropy()) + std::to_string(::getpid());
  return path.parent_path() / ("." + path.filename().string() + ".tmp-" + tag);
}

// The rename is only durable once the data is on disk.
void sync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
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
      out.flush();
      if (!out) throw FileAccessError("writing '" + path.string() + "' failed (disk full?)");
    }
    sync_file(temp);
    fs::rename(temp, path);
  } catch (const fs::filesystem_error& e) {
    fs::remove(temp, ec);
    throw FileAccessError("cannot write '" + path.string() + "': " + e.code().message());
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  write_file_atomically(path, [content](std::ostream& out) {
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

}  // namespace r3m
