// agridem: the command-line program (docs/cli.md).
//   agridem run SCENARIO [-o DIR] [--threads N] [--speedup X | --real-rate] [--steps N]
//               [--duration T] [--flush-interval S] [--profile] [-q]
//   agridem check SCENARIO
//   agridem mesh FILE [--unit mm] [--density "7850 kg/m^3"]
//   agridem info RESULT.h5
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/mesh_report.h"
#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "apps/units.h"

namespace {

// Set by SIGINT / SIGTERM, read by the step loop between steps.
std::atomic<bool> g_stopRequested{false};

extern "C" void onStopSignal(int) {
  g_stopRequested.store(true);
  // A second Ctrl-C ends the program at once.
  std::signal(SIGINT, SIG_DFL);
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

  std::string scenarioPath, outputDir, meshPath, resultPath;
  // The mesh options are physical quantities, read like scenario values (apps/units.h).
  std::string unitText = "m", densityText = "7850";
  int threads = 0;  // 0: every core of the machine
  std::optional<double> speedup;
  bool realRate = false, quiet = false, profile = false;
  double flushInterval = app::kDefaultFlushInterval;
  std::optional<long long> maxSteps;
  std::optional<double> duration;

  CLI::App* run = cli.add_subcommand("run", "run a scenario and write its output folder");
  run->add_option("scenario", scenarioPath, "scenario file (YAML)")->required();
  run->add_option("-o,--output", outputDir, "output folder (default: results/<scenario name>)");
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
  mesh->add_option("--unit", unitText,
                   "length unit of the file: a unit (m, mm, in, ...), a length (\"25.4 mm\") or metres (0.001)");
  mesh->add_option("--density", densityText,
                   "density for the mass properties: \"7.85 g/cm^3\", or kg/m^3 for a bare number (default 7850)");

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
      // Bad values are named with the option, the value and the rule, as scenario values are.
      std::string error;
      const std::optional<double> unit = app::parseLengthUnit(unitText, error);
      if (!unit) {
        std::cerr << "agridem mesh: --unit \"" << unitText << "\": " << error << "\n";
        return app::kExitUsage;
      }
      const std::optional<double> density = app::parsePositiveQuantityAs(densityText, app::dim::kDensity, error);
      if (!density) {
        std::cerr << "agridem mesh: --density \"" << densityText << "\": " << error << "\n";
        return app::kExitUsage;
      }
      std::cout << app::describeMesh(meshPath, *unit, *density);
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
      if (!r.resultFile.empty()) std::cerr << "output: " << r.outputDir << "\n";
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
