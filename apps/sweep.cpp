// agridem sweep (study_run.h): case folders, resume, the table.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario.h"
#include "apps/study_plot.h"
#include "apps/study_run.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// The marker of a finished case: "<exit code> <wall time s>", written after the run ended.
constexpr const char* kDoneFile = "case_done.txt";
constexpr const char* kCaseFile = "case.yaml";

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeText(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw OutputError(tmp.string() + ": cannot write the file");
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) throw OutputError(p.string() + ": cannot write the file: " + ec.message());
}

}  // namespace

std::string caseFolderName(int number, int count) {
  const std::string n = std::to_string(number);
  const size_t width = std::to_string(std::max(count, 1)).size();
  return std::string(width > n.size() ? width - n.size() : 0, '0') + n;
}

PreparedCase prepareCase(const StudyDef& study, const CaseValues& values, int number, int count,
                         const std::string& dir) {
  PreparedCase p;
  const fs::path caseDir = fs::path(dir) / "cases" / caseFolderName(number, count);
  p.job = {number, caseDir.string(), (caseDir / kCaseFile).string()};
  const std::string text = caseScenarioText(study, values, caseDir.string());
  const fs::path done = caseDir / kDoneFile;
  if (fs::is_regular_file(done) && fs::is_regular_file(p.job.caseFile) && readText(p.job.caseFile) == text) {
    std::istringstream marker(readText(done));
    CaseOutcome o;
    o.number = number;
    if (marker >> o.exitCode >> o.wallTime && o.finished()) {
      p.done = true;
      p.result = finishCase(study, p.job, values, o);
      return p;
    }
  }
  // A new case, a changed one, or one that did not finish: from the start.
  std::error_code ec;
  fs::remove_all(caseDir, ec);
  fs::create_directories(caseDir, ec);
  if (ec) throw OutputError(caseDir.string() + ": cannot create the case folder: " + ec.message());
  writeText(p.job.caseFile, text);
  return p;
}

CaseResult finishCase(const StudyDef& study, const CaseJob& job, const CaseValues& values, const CaseOutcome& o) {
  CaseResult r;
  r.number = job.number;
  r.values = values;
  r.exitCode = o.exitCode;
  r.wallTime = o.wallTime;
  r.status = o.exitCode < 0 ? "not run (killed or could not start)" : "no summary (exit " + std::to_string(o.exitCode) + ", see run.log)";
  readCaseSummary(study, job.caseDir, r);
  if (o.finished()) {
    std::ostringstream marker;
    marker << o.exitCode << " " << o.wallTime << "\n";
    writeText(fs::path(job.caseDir) / kDoneFile, marker.str());
  }
  return r;
}

int runSweep(const StudyDef& study, CaseExecutor& executor, const StudyRunOptions& options) {
  std::ostream& log = options.log ? *options.log : std::cerr;
  const std::vector<CaseValues> cases = designCases(study);
  validateCases(study, cases);
  const int count = static_cast<int>(cases.size());

  std::error_code ec;
  fs::create_directories(fs::path(options.outputDir) / "cases", ec);
  if (ec) throw OutputError(options.outputDir + ": cannot create the output folder: " + ec.message());
  std::vector<CaseResult> rows;
  std::vector<CaseJob> jobs;
  for (int i = 0; i < count; ++i) {
    PreparedCase p = prepareCase(study, cases[static_cast<size_t>(i)], i + 1, count, options.outputDir);
    if (p.done) rows.push_back(p.result);
    else jobs.push_back(p.job);
  }
  log << study.file << ": " << count << " cases";
  if (!rows.empty()) log << ", " << rows.size() << " finished before";
  log << "; running " << jobs.size() << " on " << executor.describe() << "\n";
  writeResults(study, options.outputDir, rows, false);

  int notRun = 0;
  executor.run(jobs, [&](const CaseOutcome& o) {
    const CaseJob& job = jobs[static_cast<size_t>(std::find_if(jobs.begin(), jobs.end(), [&o](const CaseJob& j) {
                                                   return j.number == o.number;
                                                 }) - jobs.begin())];
    CaseResult r = finishCase(study, job, cases[static_cast<size_t>(o.number - 1)], o);
    if (!o.finished()) ++notRun;
    rows.push_back(r);
    writeResults(study, options.outputDir, rows, false);
    if (!options.quiet)
      log << "case " << o.number << "/" << count << ": " << r.status << " (" << std::fixed << std::setprecision(2)
          << o.wallTime << " s)" << std::defaultfloat << "\n";
  });
  const bool interrupted = options.stop && options.stop->load();
  log << formatResults(study, rows, false);
  const std::vector<std::string> plots = writeStudyPlots(study, options.outputDir, rows, false);
  log << "table: " << (fs::path(options.outputDir) / "results.csv").string() << " (and results.h5); "
      << plots.size() << " plots in " << (fs::path(options.outputDir) / "plots").string() << "/ (SVG; PNG: "
      << "/usr/bin/python3 tools/plot_study.py " << options.outputDir << ")\n";
  if (interrupted) {
    log << "interrupted: " << rows.size() << " of " << count << " cases in the table; run the same command again to run the rest\n";
    return kExitInterrupted;
  }
  if (notRun > 0) {
    log << notRun << " cases did not end with a result (see their run.log); run the same command again to retry them\n";
    return kExitNumerical;
  }
  return kExitOk;
}

}  // namespace app
