// Atomic file writes: readers see the old file or the whole new one, never a part.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace drape {

/// Writes `bytes` to `<path>.<pid>.tmp` beside `path`, flushes it to disk, then renames
/// it over `path`. On any failure the temporary file is removed and std::runtime_error
/// names the path and the cause; `path` is left as it was.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// The whole content of a file. Throws std::runtime_error naming the path when it cannot
/// be opened.
std::string read_file(const std::filesystem::path& path);

/// The temporary file this process is writing now, removed by the SIGINT/SIGTERM handler
/// of install_signal_cleanup() (one at a time; write_file_atomic() sets and clears it).
void set_pending_temporary(const std::filesystem::path& tmp);
void clear_pending_temporary();
/// On SIGINT and SIGTERM: remove the pending temporary, then die of the signal as
/// before. A killed run leaves no `*.tmp` behind (SIGKILL cannot be caught: the next
/// run's remove_stale_temporaries() sweeps those).
void install_signal_cleanup();

/// In a forked worker: SIGTERM when the parent process `parent` dies (so a killed parent
/// leaves no worker writing), and exit at once if it already has.
void die_with_parent(long parent);

/// An advisory lock (flock) on `<dir>/.lock`, held while a process writes the folder (the
/// simulate stage an output folder's cache). The system drops it when the process ends, however it ends,
/// so a folder whose lock nobody holds is not being written (directory_locked()).
class DirectoryLock {
 public:
  /// Takes the lock, creating the folder and the lock file as needed. Throws
  /// std::runtime_error naming the folder when another process holds it.
  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

/// Whether another process holds the DirectoryLock on `dir` now.
bool directory_locked(const std::filesystem::path& dir);

/// Removes leftover `*.tmp` files (from killed runs) in `dir`; returns how many.
int remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace drape
