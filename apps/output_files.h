// The small files beside the HDF5 result: the XDMF index for ParaView, summary.json, and the
// CSV of the main curve. All are written to a temporary name and renamed, so a reader never
// sees half a file.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace app {

/// One value of summary.json: a number, a text, null (a quantity the run did not reach, such
/// as the force at 75 % deflection of a run stopped earlier), or an object of further values
/// (`members`, when `isObject`; e.g. the run's "profile").
struct SummaryValue {
  SummaryValue(std::string k, std::optional<double> n, std::optional<std::string> t)
      : key(std::move(k)), number(n), text(std::move(t)) {}
  /// An object value: `m` as its members, in this order.
  static SummaryValue object(std::string k, std::vector<SummaryValue> m) {
    SummaryValue v(std::move(k), std::nullopt, std::nullopt);
    v.isObject = true;
    v.members = std::move(m);
    return v;
  }
  std::string key;
  std::optional<double> number;
  std::optional<std::string> text;
  bool isObject = false;
  std::vector<SummaryValue> members;
};

/// Writes `entries` as a JSON object to `path` (temp + rename), an object value as a nested
/// object. Throws OutputError.
void writeSummaryJson(const std::string& path, const std::vector<SummaryValue>& entries);

/// Writes a CSV with a header line and one row per point (temp + rename). Throws OutputError.
void writeCurveCsv(const std::string& path, const std::vector<std::string>& header,
                   const std::vector<std::vector<double>>& rows);

/// What the XDMF file refers to in the HDF5 file.
struct XdmfLayout {
  std::string h5FileName;                      ///< relative to the XDMF file
  std::vector<double> frameTimes;              ///< (unit: s)
  int sphereCount = 0;
  bool hasParticles = true;
  std::vector<std::pair<std::string, std::pair<int, int>>> bodies;  ///< name, (vertices, triangles)
};

/// Writes the XDMF 3 index (temporal collection of spheres as points with radius and type, and
/// each machine mesh over time). Throws OutputError.
void writeXdmf(const std::string& path, const XdmfLayout& layout);

/// JSON string escape.
std::string jsonEscape(const std::string& s);

}  // namespace app
