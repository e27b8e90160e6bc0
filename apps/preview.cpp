// `agridem preview` (apps/preview.h): the set-up's geometry as JSON, drawn by tools/preview.py.
#include "apps/preview.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <system_error>
#include <vector>

#include "apps/runner.h"

extern char** environ;

namespace app {
namespace {

namespace fs = std::filesystem;

#ifndef AGRIDEM_PREVIEW_TOOL
#define AGRIDEM_PREVIEW_TOOL "tools/preview.py"
#endif

// Runs `argv` (searched on PATH); its output to /dev/null when `quiet`. Returns the exit
// status, or -1 when it could not be started.
int runProgram(const std::vector<std::string>& argv, bool quiet) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void writePoints(std::ostream& out, const std::vector<Eigen::Vector3d>& points) {
  out << "[";
  for (size_t i = 0; i < points.size(); ++i)
    out << (i ? "," : "") << "[" << points[i].x() << "," << points[i].y() << "," << points[i].z() << "]";
  out << "]";
}

// A JSON string (names are the scenario's keys: letters, digits, _ and -, but quote safely).
std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

}  // namespace

void writePreviewGeometry(const std::string& path, const std::string& scenarioName, const SetupFindings& g) {
  std::ofstream out(path);
  out << std::setprecision(9);
  out << "{\"scenario\":" << jsonString(scenarioName) << ",\"unit\":\"m\",\"impact_time_s\":";
  if (g.impactTime) out << *g.impactTime;
  else out << "null";
  out << ",\"parts\":[";
  for (size_t p = 0; p < g.parts.size(); ++p) {
    const SetupPartGeometry& part = g.parts[p];
    out << (p ? "," : "") << "{\"name\":" << jsonString(part.name) << ",\"vertices\":";
    writePoints(out, part.vertices);
    out << ",\"vertices_at_impact\":";
    writePoints(out, part.verticesAtImpact);
    out << ",\"triangles\":[";
    for (size_t t = 0; t < part.triangles.size(); ++t)
      out << (t ? "," : "") << "[" << part.triangles[t][0] << "," << part.triangles[t][1] << "," << part.triangles[t][2] << "]";
    out << "]}";
  }
  out << "],\"sphere_centers\":";
  writePoints(out, g.sphereCenters);
  out << ",\"sphere_radii\":[";
  for (size_t s = 0; s < g.sphereRadii.size(); ++s) out << (s ? "," : "") << g.sphereRadii[s];
  out << "]}\n";
  out.close();
  if (!out) throw OutputError("cannot write " + path);
}

std::string findPythonWithMatplotlib() {
  std::vector<std::string> candidates;
  if (const char* chosen = std::getenv("AGRIDEM_PYTHON"); chosen != nullptr && *chosen != '\0') candidates = {chosen};
  else candidates = {"/usr/bin/python3", "python3"};
  for (const std::string& python : candidates)
    if (runProgram({python, "-c", "import matplotlib"}, true) == 0) return python;
  return "";
}

int previewScenario(const ScenarioDef& def, const std::string& pngPath, std::ostream& log) {
  const SetupFindings findings = checkScenarioSetup(def);
  for (const std::string& e : findings.errors) log << "check: " << e << "\n";
  if (!findings.errors.empty())
    log << "check: " << findings.errors.size() << (findings.errors.size() == 1 ? " problem" : " problems")
        << ": `agridem run` would refuse this set-up; the picture shows it\n";
  for (const std::string& w : findings.warnings) log << "check: warning: " << w << "\n";
  const std::string python = findPythonWithMatplotlib();
  if (python.empty()) {
    const char* chosen = std::getenv("AGRIDEM_PYTHON");
    log << "agridem preview: no Python with the module matplotlib (tried "
        << (chosen && *chosen ? std::string(chosen) + " from AGRIDEM_PYTHON" : std::string("/usr/bin/python3 and python3"))
        << "): install it with `apt-get install python3-matplotlib`\n";
    return kExitOutput;
  }
  const std::string tool = AGRIDEM_PREVIEW_TOOL;
  if (!fs::is_regular_file(tool)) {
    log << "agridem preview: the drawing tool " << tool << " is missing\n";
    return kExitOutput;
  }
  const fs::path json = fs::temp_directory_path() / ("agridem-preview-" + std::to_string(getpid()) + ".json");
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove(p, ec);
    }
  } removeJson{json};
  writePreviewGeometry(json.string(), def.name, findings);
  const int rc = runProgram({python, tool, json.string(), "-o", pngPath}, false);
  if (rc != 0) {
    log << "agridem preview: " << tool << " failed (exit status " << rc << "); " << pngPath << " not written\n";
    return kExitOutput;
  }
  log << "preview: " << pngPath << "\n";
  return kExitOk;
}

}  // namespace app
