// The fuzz campaign over the shipped scenarios and meshes (docs/fuzzing.md): a scratch copy of
// scenarios/ and meshes/, one mutant per seed put in place there, read and checked through the
// functions `agridem check` calls, run a few steps when accepted, and judged by the rules of
// mutant_verdict.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "tests/fuzz/mesh_mutator.h"
#include "tests/fuzz/mutant_verdict.h"
#include "tests/fuzz/yaml_mutator.h"

namespace agridem_fuzz {

/// The finest sphere radius a specimen of the scratch copy is built at (mm): the study's. The
/// calibrated set's 0.644 mm builds 20 859 particles, and every accepted mutant of the three
/// scenarios that include it would build them twice (check, then run), about 100 times the cost
/// of a mutant at the study's radius, while the readers and checks under test do not depend on
/// the radius (docs/fuzzing.md, "What is mutated").
inline constexpr const char* kFuzzFinestSphereRadiusMm = "2.57623";

/// `yamlText` with every `sphere_radius: X mm` finer than kFuzzFinestSphereRadiusMm set to it
/// (the rest of the line, its comment included, kept); the text of each scratch copy's file.
std::string coarsenedForFuzzing(const std::string& yamlText);

/// A shipped scenario that the mutants start from: its main file and the files it reads.
struct BaseScenario {
  std::filesystem::path main;                   ///< in the scratch copy
  std::vector<std::filesystem::path> files;     ///< main file and its includes (mutation targets)
  std::vector<std::filesystem::path> meshes;    ///< the mesh files its parts read
};

/// One mutant: what was mutated, how, and the file the scenario is read from.
struct Mutant {
  std::uint64_t seed = 0;
  std::filesystem::path scenario;  ///< the main file to read
  std::string target;              ///< the file mutated, relative to the scratch folder
  std::string description;         ///< the mutation(s), with lines or bytes
};

/// The scratch copy of the source tree's scenarios/ and meshes/ and the mutants made in it.
class FuzzWorkspace {
 public:
  /// Copies scenarios/ and meshes/ of `sourceDir` into `root` and reads every shipped scenario
  /// once (they must load: they are the starting points).
  FuzzWorkspace(const std::filesystem::path& sourceDir, const std::filesystem::path& root);

  const std::filesystem::path& root() const { return m_root; }
  const std::vector<BaseScenario>& bases() const { return m_bases; }

  /// Puts the mutant of `seed` in place (files overwritten in the scratch copy); restore()
  /// puts the originals back.
  Mutant make(std::uint64_t seed);
  void restore();

 private:
  void write(const std::filesystem::path& file, const std::string& bytes);
  std::string mutateOneMesh(std::mt19937_64& rng, const std::filesystem::path& source,
                            const std::filesystem::path& destination, std::string& description);

  std::filesystem::path m_root;
  std::vector<BaseScenario> m_bases;
  std::vector<std::filesystem::path> m_allMeshes;
  std::map<std::filesystem::path, std::string> m_originals;  ///< every file of the copy
  std::vector<std::filesystem::path> m_touched;              ///< written by the current mutant
  MeshPathTargets m_meshTargets;
};

/// Options of runMutant.
struct MutantRunOptions {
  int steps = 5;                     ///< DEM steps of an accepted mutant
  std::filesystem::path outputDir;   ///< its output folder (replaced each time)
  int threads = 1;
};

/// Reads, checks and (when accepted) runs the mutant's scenario in this process; the verdict.
Verdict runMutant(const Mutant& mutant, const std::filesystem::path& scratchRoot, const MutantRunOptions& options);

}  // namespace agridem_fuzz
