// A scratch folder for one test process of the apps tests, and the files they read and write.
#pragma once

#include <unistd.h>

#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace agridem_test {

/// The whole text of a file ("" when it cannot be read: the test's own checks then fail).
inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The number after `"key": ` in a summary.json's text; NaN when the key is absent, null or
/// not a number.
inline double summaryNumber(const std::string& json, const std::string& key) {
  std::string quoted = "\"";  // built by append: GCC 12's -Wrestrict misfires on literal + string
  quoted.append(key).append("\": ");
  const size_t at = json.find(quoted);
  if (at == std::string::npos) return std::nan("");
  try {
    return std::stod(json.substr(at + quoted.size()));
  } catch (const std::exception&) {
    return std::nan("");
  }
}

/// Writes `text` as the whole of file `p`.
inline void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

/// A folder of this test process alone (other builds' tests share the temporary folder, and
/// a result folder holds a lock), emptied at the start and removed at the end.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : m_path(std::filesystem::path(testing::TempDir()) / (name + "_" + std::to_string(getpid()))) {
    std::filesystem::remove_all(m_path);
    std::filesystem::create_directories(m_path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return m_path; }

 private:
  std::filesystem::path m_path;
};

}  // namespace agridem_test
