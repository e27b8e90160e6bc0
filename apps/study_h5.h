// The results table of a study as HDF5 (DIR/results.h5): one dataset per column under
// /results, float64 for numbers (NaN where a case has none), variable-length strings for text.
// Only study_h5.cpp sees the HDF5 API.
#pragma once

#include <string>
#include <vector>

namespace app {

/// One column of the table.
struct StudyColumn {
  std::string name;              ///< as in results.csv, e.g. "solver.duration [s]"
  bool isText = false;
  std::vector<double> numbers;   ///< !isText
  std::vector<std::string> text; ///< isText
};

/// Writes the columns to `path` (temp + rename); the attribute `study` names the study file
/// and `columns` lists the column names in table order. Throws OutputError.
void writeStudyH5(const std::string& path, const std::string& studyFile, const std::vector<StudyColumn>& columns);

}  // namespace app
