// The output folder of a run (docs/output.md, "The output folder"): chosen so that no run
// loses or mixes another's result, locked for the run, and the temporary files the run writes
// registered so that no exit (a second Ctrl-C included) leaves one behind.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace app {

/// Name of the lock file inside an output folder while a run writes there.
inline constexpr const char* kLockFileName = ".agridem.lock";

/// Whether `fileName` (no folder) is a file agridem writes into an output folder: `*.h5`,
/// `*.xdmf`, `*_curve.csv`, `summary.json`, or one of those under a temporary name (`.tmp`).
bool isResultFileName(const std::string& fileName);

/// The regular files of `dir` that isResultFileName accepts, sorted; empty for a folder that
/// does not exist.
std::vector<std::string> resultFilesIn(const std::string& dir);

/// Creates and reserves a folder of its own for a run without -o: `base/name`, else
/// `base/name-2`, `base/name-3`, ... (the first that did not exist: created with one mkdir,
/// so two runs never get the same one). Throws OutputError.
std::string reserveNewFolder(const std::string& base, const std::string& name);

/// The lock of an output folder, held for the run: the file kLockFileName, created if missing,
/// flock()ed without waiting, the holder's pid inside. Released (file removed) on destruction;
/// a process that dies releases the flock with it, and its lock file is then stale: the next
/// run takes it over and says so in `note()`.
class FolderLock {
 public:
  /// Throws OutputError naming the folder (and the pid of the run holding it) when another
  /// process holds the lock, or the reason the lock file could not be made.
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  /// Non-empty when a stale lock of a dead run was taken over.
  const std::string& note() const { return m_note; }

 private:
  std::string m_path;
  int m_fd = -1;
  std::string m_note;
};

/// The output folder of one run, opened by openOutputFolder.
struct OutputFolder {
  std::string dir;
  std::unique_ptr<FolderLock> lock;        ///< held until the run has written everything
  std::vector<std::string> oldFiles;       ///< an earlier result (file names), with overwrite
  /// Removes oldFiles but `keep` (a file name the new run is writing). Throws OutputError.
  void removeOldResult(const std::string& keep) const;
};

/// Opens the folder of a run of scenario `name`: `requested` (created if missing), or with
/// `requested` empty a new folder of its own under results/ (reserveNewFolder). Locks it. A
/// folder holding a result (resultFilesIn) is refused unless `overwrite`; then the result is
/// listed in oldFiles, for the run to remove once it has started writing. Throws OutputError
/// naming the folder and the rule.
OutputFolder openOutputFolder(const std::string& requested, const std::string& name, bool overwrite);

/// Temporary files of the running program, removed by removeTemporaryFilesNow() from a signal
/// handler. At most kMaxTemporaryFiles at a time (the run writes one or two at once); paths
/// longer than 4095 bytes are not registered (they are still removed on every ordinary exit).
inline constexpr int kMaxTemporaryFiles = 8;
void registerTemporaryFile(const std::string& path);
void unregisterTemporaryFile(const std::string& path);
/// Async-signal-safe: unlink()s every registered file (a second Ctrl-C, then _exit).
void removeTemporaryFilesNow() noexcept;

/// "strerror(errnum)" as a std::string (thread-safe).
std::string errnoText(int errnum);

}  // namespace app
