// DIR/results.h5 of a study (study_h5.h).
#include "apps/study_h5.h"

#include <cstdio>
#include <filesystem>

#include <H5Cpp.h>

#include "apps/output_h5.h"

namespace app {

void writeStudyH5(const std::string& path, const std::string& studyFile, const std::vector<StudyColumn>& columns) {
  const std::string tmp = path + ".tmp";
  try {
    H5::Exception::dontPrint();
    H5::H5File file(tmp, H5F_ACC_TRUNC);
    H5::Group group = file.createGroup("/results");
    const H5::StrType varString(H5::PredType::C_S1, H5T_VARIABLE);
    const H5::DataSpace scalar(H5S_SCALAR);
    group.createAttribute("study", varString, scalar).write(varString, studyFile);
    std::vector<const char*> names;
    for (const StudyColumn& c : columns) names.push_back(c.name.c_str());
    const hsize_t nCols = names.size();
    group.createAttribute("columns", varString, H5::DataSpace(1, &nCols)).write(varString, names.data());
    for (const StudyColumn& c : columns) {
      // '/' separates HDF5 groups: a unit such as [m/s] is written [m per s] in the dataset name.
      std::string name;
      for (char ch : c.name) name += ch == '/' ? std::string(" per ") : std::string(1, ch);
      const hsize_t n = c.isText ? c.text.size() : c.numbers.size();
      const H5::DataSpace space(1, &n);
      if (c.isText) {
        std::vector<const char*> text;
        for (const std::string& s : c.text) text.push_back(s.c_str());
        H5::DataSet set = group.createDataSet(name, varString, space);
        if (n > 0) set.write(text.data(), varString);
      } else {
        H5::DataSet set = group.createDataSet(name, H5::PredType::IEEE_F64LE, space);
        if (n > 0) set.write(c.numbers.data(), H5::PredType::NATIVE_DOUBLE);
      }
    }
  } catch (const H5::Exception& e) {
    std::remove(tmp.c_str());
    throw OutputError(path + ": cannot write the results table: " + e.getDetailMsg());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw OutputError(path + ": cannot write the results table: " + ec.message());
}

}  // namespace app
