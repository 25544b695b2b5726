// Atomic writes when the disk fills up, and stale temporaries (issue 18).
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <csignal>

#include "../common/temp_dir.h"
#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"

namespace r3m {
namespace {

using testing::slurp;
using testing::TempDir;

std::vector<std::string> names_in(const std::filesystem::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

// A full disk, simulated by the kernel: RLIMIT_FSIZE makes write() fail with
// EFBIG past the limit (SIGXFSZ ignored), the same failure path as ENOSPC.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &old_);
    rlimit limited = old_;
    limited.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limited);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

TEST(AtomicFile, FullDiskKeepsThePreviousFileAndLeavesNoTemporary) {
  TempDir dir;
  const auto path = dir / "checkpoint.pt";
  write_file_atomically(path, std::string(1000, 'a'));
  std::string message;
  {
    FileSizeLimit limit(64 * 1024);
    try {
      write_file_atomically(path, std::string(1 << 20, 'b'));
    } catch (const FileAccessError& e) {
      message = e.what();
    }
  }
  EXPECT_NE(message.find("disk full"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_EQ(slurp(path), std::string(1000, 'a')) << "the previous file is intact";
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"checkpoint.pt"}) << "no temporary left";
}

TEST(AtomicFile, FailingWriterLeavesNoTemporary) {
  TempDir dir;
  EXPECT_THROW(write_file_atomically(dir / "x.bin",
                                     [](std::ostream& out) {
                                       out << "partial";
                                       throw InputError("the writer gave up");
                                     }),
               InputError);
  EXPECT_TRUE(names_in(dir.path()).empty());
}

TEST(AtomicFile, StaleTemporariesOfOurNamingAreRemovedOnly) {
  TempDir dir;
  for (const char* name :
       {".checkpoint.pt.tmp-123456", ".mesh.obj.tmp-9", "keep.txt", ".hidden", "x.tmp-1", ".a.tmp-12ab", ".tmp-5"})
    dir.write(name, "x");
  std::filesystem::create_directory(dir / ".dir.tmp-77");
  EXPECT_EQ(remove_stale_temporaries(dir.path()), 2u);
  EXPECT_EQ(names_in(dir.path()),
            (std::vector<std::string>{".a.tmp-12ab", ".dir.tmp-77", ".hidden", ".tmp-5", "keep.txt", "x.tmp-1"}));
  EXPECT_EQ(remove_stale_temporaries(dir / "missing"), 0u);
}

}  // namespace
}  // namespace r3m
