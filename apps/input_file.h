// Reading the files a user names (scenarios, includes, study files, meshes, result files) with
// the system's reason when that fails, so that every message can say why in plain words
// instead of failing later on an empty text or an exception of std::filesystem.
#pragma once

#include <string>

namespace app {

/// Empty when `path` names a regular file this process may read. Otherwise the reason, as the
/// system words it (strerror): "No such file or directory", "Permission denied", "Is a
/// directory", "Too many levels of symbolic links", ...; or "not a regular file (a FIFO, a
/// device or a socket)". Opens the file without blocking (a FIFO would wait for a writer).
std::string unreadableFileReason(const std::string& path);

/// Reads the whole of `path` into `text`. Returns false with `reason` set as
/// unreadableFileReason does (or to the read error); `text` is then empty.
bool readInputFile(const std::string& path, std::string& text, std::string& reason);

}  // namespace app
