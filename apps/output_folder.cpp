// Output folders: reservation, lock, temporary-file registry (apps/output_folder.h).
#include "apps/output_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "apps/output_h5.h"

namespace app {
namespace {

namespace fs = std::filesystem;

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The registry of temporary files. A slot is free (0), being filled (1) or holds a path (2);
// the signal handler reads only slots in state 2, whose text is complete.
constexpr size_t kPathBytes = 4096;
std::array<std::array<char, kPathBytes>, kMaxTemporaryFiles> g_tempPaths{};
std::array<std::atomic<int>, kMaxTemporaryFiles> g_tempState{};

}  // namespace

std::string errnoText(int errnum) {
  char buf[256];
  // GNU strerror_r returns the text (maybe not in buf).
  return std::string(strerror_r(errnum, buf, sizeof buf));
}

bool isResultFileName(const std::string& fileName) {
  std::string name = fileName;
  if (endsWith(name, ".tmp")) name.resize(name.size() - 4);
  return name == "summary.json" || endsWith(name, ".h5") || endsWith(name, ".xdmf") || endsWith(name, "_curve.csv");
}

std::vector<std::string> resultFilesIn(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    std::error_code typeError;
    if (e.is_regular_file(typeError) && isResultFileName(e.path().filename().string()))
      out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string reserveNewFolder(const std::string& base, const std::string& name) {
  std::error_code ec;
  fs::create_directories(base, ec);
  if (ec) throw OutputError(base + ": cannot create the folder for results: " + ec.message());
  for (int n = 1; n < 100000; ++n) {
    const fs::path dir = fs::path(base) / (n == 1 ? name : name + "-" + std::to_string(n));
    // mkdir fails with EEXIST for a folder (or file) already there: then try the next name.
    if (::mkdir(dir.c_str(), 0777) == 0) return dir.string();
    if (errno != EEXIST) throw OutputError(dir.string() + ": cannot create the output folder: " + errnoText(errno));
  }
  throw OutputError(base + ": no free folder name for " + name + " (" + name + "-2 .. " + name + "-99999 exist)");
}

FolderLock::FolderLock(const std::string& dir) : m_path((fs::path(dir) / kLockFileName).string()) {
  // Open, flock, then check that the file locked is still the one at the path: a run that
  // ends removes its lock file, and a run that opened it just before holds a lock on nothing.
  for (int attempt = 0; attempt < 10; ++attempt) {
    const int fd = ::open(m_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw OutputError(dir + ": cannot create the lock file " + kLockFileName + ": " + errnoText(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char pid[32] = {};
      const ssize_t n = ::pread(fd, pid, sizeof pid - 1, 0);
      ::close(fd);
      if (err == EWOULDBLOCK) {
        std::string holder = n > 0 ? std::string(pid, static_cast<size_t>(n)) : std::string("?");
        while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
        throw OutputError(dir + ": another agridem run (pid " + holder +
                          ") is writing into this folder; choose another folder with -o");
      }
      throw OutputError(dir + ": cannot lock " + kLockFileName + ": " + errnoText(err));
    }
    struct stat opened {}, atPath {};
    if (::fstat(fd, &opened) != 0 || ::stat(m_path.c_str(), &atPath) != 0 || opened.st_ino != atPath.st_ino ||
        opened.st_dev != atPath.st_dev) {
      ::close(fd);
      continue;  // removed or replaced since we opened it: again
    }
    // Ours. A pid already inside is that of a run that died holding it.
    char old[32] = {};
    const ssize_t n = ::pread(fd, old, sizeof old - 1, 0);
    if (n > 0) {
      std::string pid(old, static_cast<size_t>(n));
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      m_note = dir + ": took over the lock of an agridem run that is gone (pid " + pid + ")";
    }
    const std::string mine = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, mine.data(), mine.size(), 0) != static_cast<ssize_t>(mine.size())) {
      const int err = errno;
      ::close(fd);
      throw OutputError(dir + ": cannot write the lock file " + kLockFileName + ": " + errnoText(err));
    }
    m_fd = fd;
    registerTemporaryFile(m_path);
    return;
  }
  throw OutputError(dir + ": the lock file " + kLockFileName + " keeps changing: another run is starting there");
}

FolderLock::~FolderLock() {
  if (m_fd < 0) return;
  // Remove while still holding the flock, so that no other run locks this file meanwhile.
  ::unlink(m_path.c_str());
  unregisterTemporaryFile(m_path);
  ::close(m_fd);
}

void OutputFolder::removeOldResult(const std::string& keep) const {
  for (const std::string& name : oldFiles) {
    if (name == keep) continue;
    const std::string path = (fs::path(dir) / name).string();
    if (::unlink(path.c_str()) != 0 && errno != ENOENT)
      throw OutputError(path + ": cannot remove this file of the earlier result (--overwrite): " + errnoText(errno));
  }
}

OutputFolder openOutputFolder(const std::string& requested, const std::string& name, bool overwrite) {
  OutputFolder out;
  if (requested.empty()) {
    out.dir = reserveNewFolder("results", name);
  } else {
    out.dir = requested;
    std::error_code ec;
    fs::create_directories(out.dir, ec);
    if (ec) throw OutputError(out.dir + ": cannot create the output folder: " + ec.message());
  }
  // The lock first: a second run into a folder in use stops here, before it looks at (or
  // removes) anything of the first.
  out.lock = std::make_unique<FolderLock>(out.dir);
  out.oldFiles = resultFilesIn(out.dir);
  if (!out.oldFiles.empty() && !overwrite) {
    std::string list;
    for (size_t i = 0; i < out.oldFiles.size() && i < 4; ++i) list += (i ? ", " : "") + out.oldFiles[i];
    if (out.oldFiles.size() > 4) list += ", ...";
    throw OutputError(out.dir + ": the output folder holds a result (" + list +
                      "); a run never writes over one: give --overwrite to replace it, or another folder with -o");
  }
  return out;
}

void registerTemporaryFile(const std::string& path) {
  if (path.size() >= kPathBytes) return;
  for (size_t i = 0; i < g_tempState.size(); ++i) {
    int expected = 0;
    if (!g_tempState[i].compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_tempPaths[i].data(), path.c_str(), path.size() + 1);
    g_tempState[i].store(2);
    return;
  }
}

void unregisterTemporaryFile(const std::string& path) {
  for (size_t i = 0; i < g_tempState.size(); ++i) {
    if (g_tempState[i].load() == 2 && path == g_tempPaths[i].data()) {
      g_tempState[i].store(0);
      return;
    }
  }
}

void removeTemporaryFilesNow() noexcept {
  for (size_t i = 0; i < g_tempState.size(); ++i)
    if (g_tempState[i].load() == 2) ::unlink(g_tempPaths[i].data());
}

}  // namespace app
