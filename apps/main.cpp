// agridem: the command-line program (docs/cli.md).
//   agridem run SCENARIO [-o DIR [--overwrite]] [--threads N] [--speedup X | --real-rate] [--steps N]
//               [--duration T] [--flush-interval S] [--profile] [-q]
//   agridem check SCENARIO
//   agridem mesh FILE [--unit mm] [--density 7850]
//   agridem info RESULT.h5
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/mesh_report.h"
#include "apps/output_folder.h"
#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "apps/units.h"

namespace {

// Set by SIGINT / SIGTERM, read by the step loop between steps.
std::atomic<bool> g_stopRequested{false};

extern "C" void onStopSignal(int) {
  // A second Ctrl-C (or SIGTERM) ends the program at once, but removes the temporary files
  // first (unlink and _exit are async-signal-safe): the folder keeps only whole files.
  if (g_stopRequested.exchange(true)) {
    app::removeTemporaryFilesNow();
    _exit(app::kExitInterrupted);
  }
}

void printProblems(const app::ScenarioError& e) {
  for (const std::string& p : e.problems()) std::cerr << p << "\n";
  std::cerr << e.problems().size() << (e.problems().size() == 1 ? " problem" : " problems")
            << " found; nothing was run\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"agridem: coupled multibody-DEM simulator for agricultural machine design"};
  cli.require_subcommand(1);

  std::string scenarioPath, outputDir, meshPath, unitText = "m", resultPath;
  int threads = 0;  // 0: every core of the machine
  double density = 7850.0;
  std::optional<double> speedup;
  bool realRate = false, quiet = false, profile = false, overwrite = false;
  double flushInterval = app::kDefaultFlushInterval;
  std::optional<long long> maxSteps;
  std::optional<double> duration;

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

  CLI::App* check = cli.add_subcommand("check", "validate a scenario without running it");
  check->add_option("scenario", scenarioPath, "scenario file (YAML)")->required();

  CLI::App* mesh = cli.add_subcommand("mesh", "show what a CAD mesh looks like to agridem");
  mesh->add_option("file", meshPath, "mesh file (STL, OBJ, PLY, glTF, ...)")->required();
  mesh->add_option("--unit", unitText, "length unit of the file (m, mm, cm, ...)");
  mesh->add_option("--density", density, "density for the mass properties (kg/m^3)")->check(CLI::PositiveNumber);

  CLI::App* info = cli.add_subcommand("info", "summary of a result file");
  info->add_option("result", resultPath, "result file (.h5)")->required();

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? app::kExitOk : app::kExitUsage;
  }

  try {
    if (*check) {
      const app::ScenarioDef def = app::loadScenario(scenarioPath);
      std::cout << app::checkScenario(def);
      return app::kExitOk;
    }
    if (*mesh) {
      std::string error;
      const std::optional<double> unit = app::parseQuantityAs("1 " + unitText, app::dim::kLength, error);
      if (!unit) {
        std::cerr << "--unit " << unitText << ": " << error << "\n";
        return app::kExitUsage;
      }
      std::cout << app::describeMesh(meshPath, *unit, density);
      return app::kExitOk;
    }
    if (*info) {
      std::cout << app::describeResultFile(resultPath);
      return app::kExitOk;
    }
    if (*run) {
      const app::ScenarioDef def = app::loadScenario(scenarioPath);
      app::RunOptions opt;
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
      opt.stopRequested = &g_stopRequested;
      std::signal(SIGINT, onStopSignal);
      std::signal(SIGTERM, onStopSignal);
      const app::RunReport r = app::runScenario(def, opt);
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
    }
  } catch (const app::ScenarioError& e) {
    printProblems(e);
    return app::kExitInvalidInput;
  } catch (const app::OutputError& e) {
    std::cerr << e.what() << "\n";
    return app::kExitOutput;
  } catch (const std::exception& e) {
    // Mesh files that cannot be read (agridem mesh) are bad input too.
    const std::string what = e.what();
    if (*mesh) {
      std::cerr << what << "\n";
      return app::kExitInvalidInput;
    }
    std::cerr << "internal error: " << what << "\n";
    return app::kExitInternal;
  }
  return app::kExitUsage;
}
