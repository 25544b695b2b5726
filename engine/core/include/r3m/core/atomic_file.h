#pragma once
/// Atomic file output: content goes to an unnamed file in the target's folder
/// (Linux O_TMPFILE; a named temporary where the system has none), which gets
/// a temporary name and is renamed over the target only once it is complete,
/// so a reader never sees a half-written file and a killed writer leaves none.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace r3m {

/// Calls `write` with a binary stream on a temporary file in the target's
/// folder, then fsyncs and renames it to `path`. On any exception (from
/// `write` or from the file system) the temporary file is removed, the target
/// is untouched, and the exception propagates (I/O failures as FileAccessError).
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

/// Convenience overload for content already in memory.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Removes the temporary files a killed writer left in `folder` (possible only
/// between linking and renaming, or without O_TMPFILE; only names
/// of write_file_atomically's own pattern, ".<name>.tmp-<digits>"; nothing
/// else is touched) and returns how many. Call it when resuming in a folder
/// no other process is writing to.
std::size_t remove_stale_temporaries(const std::filesystem::path& folder);

}  // namespace r3m
