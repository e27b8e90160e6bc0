// agridem: the command-line program (docs/cli.md).
//   agridem run SCENARIO [-o DIR [--overwrite]] [--threads N] [--speedup X | --real-rate] [--steps N]
//               [--duration T] [--flush-interval S] [--profile] [-q] [--set key.path=value ...]
//               [--checkpoint-interval T]
//   agridem resume DIR [--threads N] [--steps N] [--flush-interval S] [--checkpoint-interval T] [--profile] [-q]
//   agridem check SCENARIO [--set key.path=value ...]
//   agridem preview SCENARIO -o setup.png
//   agridem mesh FILE [--unit mm] [--density "7850 kg/m^3"]
//   agridem info RESULT.h5
//   agridem sweep STUDY [-o DIR] [--jobs N] [--threads N] [-q]       (also under mpirun)
//   agridem calibrate STUDY [-o DIR] [--jobs N] [--threads N] [-q]
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>
#include <tuple>
#include <memory>
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/input_file.h"
#include "apps/mesh_report.h"
#include "apps/output_folder.h"
#include "apps/output_h5.h"
#include "apps/preview.h"
#include "apps/resume.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "apps/set_option.h"
#include "apps/stop_signal.h"
#include "apps/study_run.h"
#include "apps/units.h"

namespace {

void printProblems(const app::ScenarioError& e) {
  for (const std::string& p : e.problems()) std::cerr << p << "\n";
  std::cerr << e.problems().size() << (e.problems().size() == 1 ? " problem" : " problems")
            << " found; nothing was run\n";
}

// agridem sweep / calibrate: locally, or under mpirun (rank 0 runs the study, the other ranks
// run the cases it sends them).
int runStudy(bool calibration, const std::string& studyPath, const std::string& outputDir, std::optional<int> jobs,
             int threads, bool quiet, int argc, char** argv) {
  if (calibration && !app::calibrateBuilt()) {
    std::cerr << "agridem calibrate: this agridem was built without NLopt (install Debian's libnlopt-cxx-dev, "
                 "e.g. with tools/setup.sh, and build again)\n";
    return app::kExitUsage;
  }
  if (!app::mpiBuilt() && app::mpiLaunched()) {
    // Every rank would run the whole study into the same folder.
    std::cerr << "agridem: started by an MPI launcher, but this agridem was built without MPI (install Debian's "
                 "libopenmpi-dev and openmpi-bin, e.g. with tools/setup.sh, and build again); on one machine use --jobs N\n";
    return app::kExitUsage;
  }
  app::installStopSignals();
  app::ExecOptions exec;
  exec.program = app::selfProgram();
  // A case's DEM threads: one unless asked (the cases themselves fill the cores).
  exec.threads = threads > 0 ? threads : 1;
  exec.jobs = jobs.value_or(std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / exec.threads));
  exec.stop = &app::stopRequestFlag();
  int rank = 0, size = 1;
  const bool mpi = app::mpiBuilt() && app::mpiLaunched();
  if (mpi) std::tie(rank, size) = app::mpiStart(&argc, &argv);
  if (rank > 0) {
    app::mpiWorkerLoop(exec);
    app::mpiFinish(rank);
    return app::kExitOk;
  }
  // Rank 0 releases the workers however it leaves (an invalid study throws).
  struct Release {
    bool on;
    ~Release() {
      if (on) app::mpiFinish(0);
    }
  } release{mpi};
  const std::unique_ptr<app::CaseExecutor> executor =
      mpi && size > 1 ? app::makeMpiExecutor(exec) : app::makeLocalExecutor(exec);
  const app::StudyDef study = app::loadStudy(studyPath, calibration);
  app::StudyRunOptions options;
  options.outputDir = outputDir.empty() ? (std::filesystem::path("results") / std::filesystem::path(studyPath).stem()).string() : outputDir;
  options.quiet = quiet;
  options.stop = &app::stopRequestFlag();
  return calibration ? app::runCalibrate(study, *executor, options) : app::runSweep(study, *executor, options);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"agridem: coupled multibody-DEM simulator for agricultural machine design"};
  cli.require_subcommand(1);

  std::string scenarioPath, outputDir, meshPath, resultPath;
  // The mesh options are physical quantities, read like scenario values (apps/units.h).
  std::string unitText = "m", densityText = "7850";
  int threads = 0;  // 0: every core of the machine
  std::optional<double> speedup;
  bool realRate = false, quiet = false, profile = false, overwrite = false;
  double flushInterval = app::kDefaultFlushInterval;
  std::optional<long long> maxSteps;
  std::optional<double> duration;
  // --set key.path=value, in the order given (run and check).
  std::vector<std::string> setTexts;

  CLI::App* run = cli.add_subcommand("run", "run a scenario and write its output folder");
  run->add_option("scenario", scenarioPath, "scenario file (YAML)")->required();
  auto* outputOpt = run->add_option("-o,--output", outputDir,
                                    "output folder (default: a new one, results/<scenario name>[-N])");
  run->add_flag("--overwrite", overwrite, "replace the result in the -o folder (refused without it)")->needs(outputOpt);
  run->add_option("--threads", threads, "threads of the DEM step (default: all cores; results are the same for any number)")->check(CLI::Range(1, 256));
  auto* speedupOpt = run->add_option("--speedup", speedup, "loading speed-up factor (overrides solver.loading_speedup)")
                         ->check(CLI::Range(1.0, 1e6));
  run->add_flag("--real-rate", realRate, "run at the study's loading rate (speed-up 1)")->excludes(speedupOpt);
  run->add_option("--steps", maxSteps, "stop after this many steps")->check(CLI::PositiveNumber);
  run->add_option("--duration", duration, "simulated time in seconds (overrides solver.duration)")->check(CLI::PositiveNumber);
  run->add_flag("-q,--quiet", quiet, "no progress output");
  run->add_option("--flush-interval", flushInterval,
                  "seconds of wall-clock time between flushes of the result file (0: after every row)")
      ->check(CLI::Range(0.0, 1e6));
  run->add_flag("--profile", profile, "print the seconds of each stage of the step loop at the end");

  // agridem resume DIR: the run of DIR goes on from its checkpoint (docs/cli.md, "resume").
  std::string resumeDir, checkpointText;
  CLI::App* resume = cli.add_subcommand("resume", "continue an interrupted or killed run from DIR/checkpoint.h5");
  resume->add_option("dir", resumeDir, "the run's output folder")->required();
  resume->add_option("--threads", threads, "threads of the DEM step (default: the run's)")->check(CLI::Range(1, 256));
  resume->add_option("--steps", maxSteps, "stop after this many more steps")->check(CLI::PositiveNumber);
  auto* resumeFlushOpt = resume->add_option("--flush-interval", flushInterval,
                                            "seconds of wall-clock time between flushes (default: the run's)")
                             ->check(CLI::Range(0.0, 1e6));
  resume->add_flag("-q,--quiet", quiet, "no progress output");
  resume->add_flag("--profile", profile, "print the seconds of each stage of the step loop at the end");
  for (CLI::App* command : {run, resume})
    command->add_option("--checkpoint-interval", checkpointText,
                        "wall-clock time between checkpoints (\"30 s\", \"5 min\"; 0 or off: none; default: 5 min "
                        "for runs estimated longer)");

  CLI::App* check = cli.add_subcommand("check", "validate a scenario without running it");
  check->add_option("scenario", scenarioPath, "scenario file (YAML)")->required();
  for (CLI::App* command : {run, check})
    command
        ->add_option("--set", setTexts,
                     "set a value over the file, by its key path: --set \"solver.duration=8 ms\" (repeatable)")
        ->allow_extra_args(false);

  std::string previewPath;
  CLI::App* preview = cli.add_subcommand("preview", "draw the parts and the specimen at the start into a PNG");
  preview->add_option("scenario", scenarioPath, "scenario file (YAML)")->required();
  preview->add_option("-o,--output", previewPath, "PNG file to write")->required();

  CLI::App* mesh = cli.add_subcommand("mesh", "show what a CAD mesh looks like to agridem");
  mesh->add_option("file", meshPath, "mesh file (STL, OBJ, PLY, glTF, ...)")->required();
  mesh->add_option("--unit", unitText,
                   "length unit of the file: a unit (m, mm, in, ...), a length (\"25.4 mm\") or metres (0.001)");
  mesh->add_option("--density", densityText,
                   "density for the mass properties: \"7.85 g/cm^3\", or kg/m^3 for a bare number (default 7850)");

  CLI::App* info = cli.add_subcommand("info", "summary of a result file");
  info->add_option("result", resultPath, "result file (.h5)")->required();

  std::string studyPath;
  std::optional<int> jobs;
  CLI::App* sweep = cli.add_subcommand("sweep", "run every case of a parameter study (docs/studies.md)");
  CLI::App* calibrate = cli.add_subcommand("calibrate", "fit a study's varied keys to measured targets (docs/studies.md)");
  for (CLI::App* study : {sweep, calibrate}) {
    study->add_option("study", studyPath, "study file (YAML)")->required();
    study->add_option("-o,--output", outputDir, "output folder (default: results/<study file name>)");
    study->add_option("--jobs", jobs, "cases at a time on this machine (default: cores / --threads)")->check(CLI::Range(1, 4096));
    study->add_option("--threads", threads, "DEM threads of each case (default 1)")->check(CLI::Range(1, 256));
    study->add_flag("-q,--quiet", quiet, "no line per case");
  }

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? app::kExitOk : app::kExitUsage;
  }

  try {
    if (*sweep || *calibrate) return runStudy(calibrate->parsed(), studyPath, outputDir, jobs, threads, quiet, argc, argv);
    // --set: located at the option's position, validated by the loader like a value of the file.
    app::LoadOptions load;
    for (size_t i = 0; i < setTexts.size(); ++i) {
      std::string error;
      const std::optional<app::KeyOverride> o = app::parseSetOption(setTexts[i], static_cast<int>(i) + 1, error);
      if (!o) {
        std::cerr << "agridem " << (*run ? "run" : "check") << ": --set " << i + 1 << " \"" << setTexts[i] << "\": " << error
                  << "\n";
        return app::kExitUsage;
      }
      load.overrides.push_back(*o);
    }
    if (*check) {
      const app::ScenarioDef def = app::loadScenario(scenarioPath, load);
      std::cout << app::checkScenario(def);
      for (const std::string& line : app::overrideLines(def.overrides)) std::cout << "  " << line << "\n";
      return app::kExitOk;
    }
    if (*preview) return app::previewScenario(app::loadScenario(scenarioPath), previewPath, std::cerr);
    if (*mesh) {
      // Bad values are named with the option, the value and the rule, as scenario values are.
      std::string error;
      const std::optional<double> unit = app::parseLengthUnit(unitText, error);
      if (!unit) {
        std::cerr << "agridem mesh: --unit \"" << unitText << "\": " << error << "\n";
        return app::kExitUsage;
      }
      std::optional<double> density = app::parsePositiveQuantityAs(densityText, app::dim::kDensity, error);
      if (density && !(error = app::partDensityProblem(*density)).empty()) density.reset();
      if (!density) {
        std::cerr << "agridem mesh: --density \"" << densityText << "\": " << error << "\n";
        return app::kExitUsage;
      }
      std::cout << app::describeMesh(meshPath, *unit, *density);
      return app::kExitOk;
    }
    if (*info) {
      // A result file that is missing or unreadable is bad input, not a failed write.
      if (const std::string reason = app::unreadableFileReason(resultPath); !reason.empty()) {
        std::cerr << "agridem info: " << resultPath << ": cannot read the file: " << reason << "\n";
        return app::kExitInvalidInput;
      }
      std::cout << app::describeResultFile(resultPath);
      return app::kExitOk;
    }
    std::optional<double> checkpointInterval;
    if (!checkpointText.empty()) {
      std::string error;
      checkpointInterval = app::parseCheckpointInterval(checkpointText, error);
      if (!checkpointInterval) {
        std::cerr << "agridem " << (*run ? "run" : "resume") << ": --checkpoint-interval \"" << checkpointText
                  << "\": " << error << "\n";
        return app::kExitUsage;
      }
    }
    // The end of a run or a resume: its message, its folder, its exit code.
    auto reportRun = [](const app::RunReport& r) {
      std::cerr << r.message << "\n";
      if (!r.outputDir.empty()) std::cerr << "output: " << r.outputDir << "\n";
      if (r.exitCode == app::kExitOutput) {
        // After a failed write (a full disk) HDF5 1.10 cannot close the file, and its own
        // clean-up at exit then crashes on it: everything is written or reported, so leave
        // without the library's exit handlers.
        std::cout.flush();
        std::cerr.flush();
        _exit(r.exitCode);
      }
      return r.exitCode;
    };
    if (*resume) {
      app::installStopSignals();
      app::setStopEndsProgram(true);
      app::RunOptions opt;
      opt.threads = threads;
      if (maxSteps) opt.maxSteps = *maxSteps;
      opt.quiet = quiet;
      opt.printProfile = profile;
      opt.checkpointInterval = checkpointInterval;
      opt.progressOnTerminal = isatty(STDERR_FILENO) != 0;
      opt.stopRequested = &app::stopRequestFlag();
      try {
        const app::ResumeSetUp setUp = app::setUpResume(
            resumeDir, opt, resumeFlushOpt->count() > 0 ? std::optional<double>(flushInterval) : std::nullopt);
        for (const std::string& line : app::overrideLines(setUp.def.overrides)) std::cerr << line << "\n";
        return reportRun(app::runScenario(setUp.def, setUp.options));
      } catch (const app::ResumeRefused& e) {
        std::cerr << "agridem resume: " << e.what() << "\n";
        return e.exitCode();
      }
    }
    if (*run) {
      // Ctrl-C while the scenario is read and built ends at once (nothing written yet).
      app::installStopSignals();
      app::setStopEndsProgram(true);
      const app::ScenarioDef def = app::loadScenario(scenarioPath, load);
      for (const std::string& line : app::overrideLines(def.overrides)) std::cerr << line << "\n";
      app::RunOptions opt;
      opt.checkpointInterval = checkpointInterval;
      opt.outputDir = outputDir;
      opt.overwrite = overwrite;
      opt.threads = threads;
      if (realRate) opt.loadingSpeedup = 1.0;
      else if (speedup) opt.loadingSpeedup = speedup;
      if (maxSteps) opt.maxSteps = *maxSteps;
      opt.duration = duration;
      opt.quiet = quiet;
      opt.flushInterval = flushInterval;
      opt.printProfile = profile;
      opt.progressOnTerminal = isatty(STDERR_FILENO) != 0;
      opt.stopRequested = &app::stopRequestFlag();
      return reportRun(app::runScenario(def, opt));
    }
  } catch (const app::ScenarioError& e) {
    printProblems(e);
    return app::kExitInvalidInput;
  } catch (const app::OutputError& e) {
    if (*info) {
      // Not a result file (or not a whole one): the input is at fault.
      std::cerr << "agridem info: " << e.what() << "\n";
      return app::kExitInvalidInput;
    }
    std::cerr << e.what() << "\n";
    return app::kExitOutput;
  } catch (const std::exception& e) {
    // Mesh files that cannot be read (agridem mesh) are bad input too.
    const std::string what = e.what();
    if (*mesh) {
      std::cerr << "agridem mesh: " << what << "\n";
      return app::kExitInvalidInput;
    }
    std::cerr << "internal error: " << what << "\n";
    return app::kExitInternal;
  }
  return app::kExitUsage;
}
