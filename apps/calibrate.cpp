// agridem calibrate (study_run.h): a Latin-hypercube start run at once, then a derivative-free
// local search (NLopt BOBYQA or Nelder-Mead) in the unit box of the varied keys (log keys in
// log(value)), every evaluation a case of the table.
#include <nlopt.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario.h"
#include "apps/study_plot.h"
#include "apps/study_run.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// The run's curve CSV (<name>_curve.csv): header and rows.
bool readRunCurve(const std::string& caseDir, std::vector<std::string>& header, std::vector<std::vector<double>>& rows) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(caseDir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 10 || name.compare(name.size() - 10, 10, "_curve.csv") != 0) continue;
    std::ifstream in(e.path());
    std::string line;
    if (!std::getline(in, line)) return false;
    std::istringstream h(line);
    for (std::string col; std::getline(h, col, ',');) header.push_back(col);
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::vector<double> row;
      for (std::string v; std::getline(f, v, ',');) row.push_back(std::strtod(v.c_str(), nullptr));
      if (row.size() == header.size()) rows.push_back(row);
    }
    return true;
  }
  return false;
}

// y at x by linear interpolation over the first pair of rows that brackets x; NaN if none.
double interpolate(const std::vector<std::vector<double>>& rows, size_t xi, size_t yi, double x) {
  for (size_t i = 1; i < rows.size(); ++i) {
    const double x0 = rows[i - 1][xi], x1 = rows[i][xi];
    if ((x0 <= x && x <= x1) || (x1 <= x && x <= x0)) {
      if (x1 == x0) return rows[i][yi];
      return rows[i - 1][yi] + (x - x0) / (x1 - x0) * (rows[i][yi] - rows[i - 1][yi]);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// Temp + rename, so that a reader (or a Ctrl-C) never sees half a file.
void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw OutputError(tmp.string() + ": cannot write the file");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw OutputError(path.string() + ": cannot write the file: " + ec.message());
}

double squaredError(double got, double want) {
  if (!std::isfinite(got)) return kMissingError * kMissingError;
  const double e = got / want - 1.0;
  return e * e;
}

}  // namespace

bool calibrateBuilt() { return true; }

double studyObjective(const StudyDef& study, const CaseResult& r, const std::string& caseDir) {
  return studyObjective(study, std::vector<CaseResult>{r}, std::vector<std::string>{caseDir});
}

double studyObjective(const StudyDef& study, const std::vector<CaseResult>& replicates,
                      const std::vector<std::string>& caseDirs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const size_t n = replicates.size();
  double sum = 0.0, weights = 0.0;
  std::vector<std::vector<std::string>> headers(n);
  std::vector<std::vector<std::vector<double>>> curves(n);
  std::vector<bool> curveRead(n, false);
  for (const TargetSpec& t : study.targets) {
    weights += t.weight;
    if (!t.isCurve) {
      // The replicates' mean figure; missing when one of them is.
      const size_t i = static_cast<size_t>(std::find(study.outputs.begin(), study.outputs.end(), t.output) - study.outputs.begin());
      double mean = n > 0 ? 0.0 : nan;
      for (const CaseResult& r : replicates) {
        const std::optional<double> got = i < r.outputs.size() ? r.outputs[i] : std::nullopt;
        mean += got.value_or(nan) / static_cast<double>(n);
      }
      sum += t.weight * squaredError(mean, t.value);
      continue;
    }
    double curve = 0.0;
    for (size_t k = 0; k < n; ++k) {
      if (!curveRead[k]) curveRead[k] = readRunCurve(caseDirs[k], headers[k], curves[k]);
      const auto xi = std::find(headers[k].begin(), headers[k].end(), t.xColumn);
      const auto yi = std::find(headers[k].begin(), headers[k].end(), t.output);
      for (const auto& [x, y] : t.measured) {
        const double got = xi == headers[k].end() || yi == headers[k].end()
                               ? nan
                               : interpolate(curves[k], static_cast<size_t>(xi - headers[k].begin()),
                                             static_cast<size_t>(yi - headers[k].begin()), x);
        curve += squaredError(got, y);
      }
    }
    sum += t.weight * curve / static_cast<double>(std::max<size_t>(t.measured.size() * n, 1));
  }
  return weights > 0.0 ? sum / weights : 0.0;
}

int runCalibrate(const StudyDef& study, CaseExecutor& executor, const StudyRunOptions& options) {
  std::ostream& log = options.log ? *options.log : std::cerr;
  // The searched ranges, then the replicate keys' combinations (run at every point).
  const size_t dims = study.vary.size() - static_cast<size_t>(study.replicateKeys);
  const int budget = study.calibrate.maxEvaluations;
  std::vector<CaseValues> replicates{CaseValues{}};
  if (study.replicateKeys > 0) {
    StudyDef listed = study;
    listed.vary.erase(listed.vary.begin(), listed.vary.begin() + static_cast<std::ptrdiff_t>(dims));
    listed.design = DesignSpec{};  // every combination
    replicates = designCases(listed);
  }
  const int perPoint = static_cast<int>(replicates.size());
  // The corners of the box first (each with every replicate): a bound or a replicate value the
  // scenario rejects is found before anything runs.
  {
    std::vector<CaseValues> corners;
    for (const CaseValues& rep : replicates)
      for (const bool upper : {false, true}) {
        CaseValues c;
        for (size_t k = 0; k < dims; ++k) c.push_back(rangeCaseValue(study.vary[k], upper ? study.vary[k].to : study.vary[k].from));
        c.insert(c.end(), rep.begin(), rep.end());
        corners.push_back(c);
      }
    validateCases(study, corners);
  }
  // best.yaml names the searched keys only (the replicates are the model's spread, not a fit).
  StudyDef searched = study;
  searched.vary.resize(dims);
  searched.replicateKeys = 0;
  std::error_code ec;
  fs::create_directories(fs::path(options.outputDir) / "cases", ec);
  if (ec) throw OutputError(options.outputDir + ": cannot create the output folder: " + ec.message());

  std::vector<CaseResult> rows;
  std::map<std::vector<double>, double> seen;  // unit coordinates -> objective
  int evaluations = 0;  // points evaluated, each `perPoint` cases
  int cases = 0;
  double best = std::numeric_limits<double>::infinity();
  CaseValues bestValues;
  std::ostringstream convergence;
  convergence << "evaluation,objective,best_objective,rms_relative_error\n";

  auto valuesAt = [&](const std::vector<double>& u) {
    CaseValues v;
    for (size_t k = 0; k < dims; ++k) v.push_back(rangeCaseValue(study.vary[k], rangeValue(study.vary[k], std::clamp(u[k], 0.0, 1.0))));
    return v;
  };
  // One point's cases (its replicates, in order) done: its objective, on every one of its rows.
  auto record = [&](std::vector<CaseResult>& reps, const std::vector<std::string>& caseDirs, int evaluation) {
    const double objective = studyObjective(study, reps, caseDirs);
    const CaseValues values(reps.front().values.begin(), reps.front().values.begin() + static_cast<std::ptrdiff_t>(dims));
    if (objective < best) {
      best = objective;
      bestValues = values;
      std::string cases_ = "case " + std::to_string(reps.front().number);
      if (reps.size() > 1) cases_ = "cases " + std::to_string(reps.front().number) + "-" + std::to_string(reps.back().number) + ", their mean";
      writeAtomically(fs::path(options.outputDir) / "best.yaml",
                      "# The best parameters of " + study.file + " (" + cases_ + ", weighted mean squared\n# relative error " +
                          formatNumber(best) + "); include this file after " + study.scenarioPath + ".\n" +
                          caseFragmentText(searched, values));
    }
    convergence << evaluation << "," << formatNumber(objective) << "," << formatNumber(best) << ","
                << formatNumber(std::sqrt(best)) << "\n";
    writeAtomically(fs::path(options.outputDir) / "convergence.csv", convergence.str());
    std::string statuses;
    for (CaseResult& r : reps) {
      r.objective = objective;
      rows.push_back(r);
      if (statuses.find(r.status) == std::string::npos) statuses += (statuses.empty() ? "" : ", ") + r.status;
    }
    writeResults(study, options.outputDir, rows, true);
    if (!options.quiet) {
      log << "evaluation " << evaluation << ": objective " << formatNumber(objective) << " (" << statuses;
      if (reps.size() > 1) log << "; the mean of cases " << reps.front().number << "-" << reps.back().number;
      log << ")\n";
    }
  };
  // Runs a batch of points at once, every replicate of each (the executor's slots); returns
  // their objectives.
  auto evaluate = [&](const std::vector<std::vector<double>>& points) {
    std::vector<double> out(points.size(), std::numeric_limits<double>::quiet_NaN());
    std::vector<CaseJob> jobs;
    std::vector<CaseValues> values;
    std::vector<size_t> pointOfJob;  // index into points
    std::map<size_t, int> evaluationOf;
    for (size_t i = 0; i < points.size(); ++i) {
      if (const auto it = seen.find(points[i]); it != seen.end()) {
        out[i] = it->second;
        continue;
      }
      if (evaluations >= budget) break;
      evaluationOf[i] = ++evaluations;
      for (const CaseValues& rep : replicates) {
        values.push_back(valuesAt(points[i]));
        values.back().insert(values.back().end(), rep.begin(), rep.end());
        const PreparedCase p = prepareCase(study, values.back(), ++cases, budget * perPoint, options.outputDir);
        jobs.push_back(p.job);
        pointOfJob.push_back(i);
      }
    }
    std::map<size_t, std::vector<std::pair<size_t, CaseResult>>> donePerPoint;  // job index, result
    executor.run(jobs, [&](const CaseOutcome& o) {
      const size_t j = static_cast<size_t>(std::find_if(jobs.begin(), jobs.end(), [&o](const CaseJob& c) {
                                             return c.number == o.number;
                                           }) - jobs.begin());
      const size_t i = pointOfJob[j];
      auto& done = donePerPoint[i];
      done.emplace_back(j, finishCase(study, jobs[j], values[j], o));
      if (static_cast<int>(done.size()) < perPoint) return;
      std::sort(done.begin(), done.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      std::vector<CaseResult> reps;
      std::vector<std::string> dirs;
      for (auto& [job, r] : done) {
        reps.push_back(r);
        dirs.push_back(jobs[job].caseDir);
      }
      record(reps, dirs, evaluationOf[i]);
      out[i] = *reps.front().objective;
      seen[points[i]] = out[i];
    });
    return out;
  };

  log << study.file << ": calibrating " << dims << " key" << (dims == 1 ? "" : "s") << " against "
      << study.targets.size() << " target" << (study.targets.size() == 1 ? "" : "s") << " on " << executor.describe()
      << "; at most " << budget << " evaluations";
  if (perPoint > 1) log << ", each the mean of " << perPoint << " replicates (cases)";
  log << "\n";

  // 1. The start: the keys' `start` values if all have one, then a Latin hypercube run at once;
  // the best point starts the local search.
  std::vector<double> x0(dims, 0.5);
  bool allStarts = true;
  for (size_t k = 0; k < dims; ++k) {
    if (study.vary[k].start) x0[k] = rangeCoordinate(study.vary[k], *study.vary[k].start);
    else allStarts = false;
  }
  double f0 = std::numeric_limits<double>::infinity();
  if (allStarts) f0 = evaluate({x0})[0];
  if (study.calibrate.startSamples > 0) {
    const std::vector<std::vector<double>> lhs = latinHypercube(study.calibrate.startSamples, static_cast<int>(dims), study.calibrate.seed);
    const std::vector<double> f = evaluate(lhs);
    for (size_t i = 0; i < f.size(); ++i)
      if (std::isfinite(f[i]) && f[i] < f0) {
        f0 = f[i];
        x0 = lhs[i];
      }
  }
  const double stopValue = study.calibrate.tolerance * study.calibrate.tolerance;
  const bool stopped = [&] { return options.stop && options.stop->load(); }();

  // 2. The local search.
  std::string why = "evaluation budget spent";
  if (!stopped && evaluations < budget && !(f0 <= stopValue)) {
    nlopt::opt opt(study.calibrate.algorithm == "nelder_mead" ? nlopt::LN_NELDERMEAD : nlopt::LN_BOBYQA,
                   static_cast<unsigned>(dims));
    opt.set_lower_bounds(std::vector<double>(dims, 0.0));
    opt.set_upper_bounds(std::vector<double>(dims, 1.0));
    opt.set_stopval(stopValue);
    // The budget is counted here, in cases run (NLopt would also count the points it asks for
    // again, which cost nothing): evaluate() ends the search when it is spent.
    opt.set_maxeval(0);
    opt.set_xtol_abs(1e-6);
    opt.set_initial_step(0.1);
    auto objective = [&](const std::vector<double>& x) {
      if (options.stop && options.stop->load()) throw nlopt::forced_stop();
      const double f = evaluate({x})[0];
      if (std::isnan(f)) throw nlopt::forced_stop();  // budget spent
      return f;
    };
    using Objective = decltype(objective);
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) { return (*static_cast<Objective*>(data))(x); },
        &objective);
    double fmin = f0;
    try {
      const nlopt::result res = opt.optimize(x0, fmin);
      why = res == nlopt::STOPVAL_REACHED ? "tolerance reached"
            : res == nlopt::MAXEVAL_REACHED ? "evaluation budget spent"
            : res == nlopt::XTOL_REACHED    ? "parameters converged (step below 1e-6 of the range)"
                                            : "the optimiser stopped (" + std::to_string(static_cast<int>(res)) + ")";
    } catch (const nlopt::forced_stop&) {
      why = options.stop && options.stop->load() ? "interrupted" : "evaluation budget spent";
    } catch (const nlopt::roundoff_limited&) {
      why = "round-off limited (the objective is as flat as the runs are precise)";
    }
  } else if (f0 <= stopValue) {
    why = "tolerance reached";
  } else if (stopped) {
    why = "interrupted";
  }

  log << formatResults(study, rows, true);
  log << "stopped: " << why << "; best: case with objective " << formatNumber(best) << " (RMS relative error "
      << formatNumber(std::sqrt(best)) << ")";
  for (size_t k = 0; k < dims && k < bestValues.size(); ++k) log << "\n  " << study.vary[k].path << " = " << bestValues[k].text;
  const std::vector<std::string> plots = writeStudyPlots(study, options.outputDir, rows, true);
  log << "\nfiles: " << (fs::path(options.outputDir) / "best.yaml").string() << ", results.csv, results.h5, convergence.csv; "
      << plots.size() << " plots in plots/ (SVG; PNG: /usr/bin/python3 tools/plot_study.py " << options.outputDir << ")\n";
  return why == "interrupted" ? kExitInterrupted : kExitOk;
}

}  // namespace app
