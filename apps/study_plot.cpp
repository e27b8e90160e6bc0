// SVG plots of a study's table (study_plot.h).
#include "apps/study_plot.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "apps/output_h5.h"

namespace app {
namespace {

namespace fs = std::filesystem;

struct Series {
  std::string label;
  std::vector<std::pair<double, double>> points;  // (x, y)
  bool line = true;
};

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

std::string tickText(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v;
  return s.str();
}

std::string safeName(const std::string& s) {
  std::string out;
  for (char c : s) {
    const char k = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ? c : '_';
    if (k != '_' || (!out.empty() && out.back() != '_')) out += k;  // one '_' for a run of others
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

// One plot: axes with five ticks each, the series as points joined by lines, a legend.
std::string svgPlot(const std::string& xLabel, const std::string& yLabel, const std::vector<Series>& series,
                    bool logX, bool logY) {
  constexpr double kW = 640, kH = 420, kLeft = 80, kRight = 20, kTop = 20, kBottom = 60;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto tx = [logX](double x) { return logX ? std::log10(x) : x; };
  auto ty = [logY](double y) { return logY ? std::log10(y) : y; };
  for (const Series& s : series)
    for (const auto& [x, y] : s.points) {
      x0 = std::min(x0, tx(x));
      x1 = std::max(x1, tx(x));
      y0 = std::min(y0, ty(y));
      y1 = std::max(y1, ty(y));
    }
  if (!(x1 > x0)) {
    x0 -= 0.5;
    x1 += 0.5;
  }
  if (!(y1 > y0)) {
    y0 -= std::abs(y0) * 0.1 + 0.5;
    y1 += std::abs(y1) * 0.1 + 0.5;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x) { return kLeft + (tx(x) - x0) / (x1 - x0) * (kW - kLeft - kRight); };
  auto py = [&](double y) { return kH - kBottom - (ty(y) - y0) / (y1 - y0) * (kH - kTop - kBottom); };
  static const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kW << "\" height=\"" << kH
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << kW - kLeft - kRight << "\" height=\""
    << kH - kTop - kBottom << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 4; ++i) {
    const double fx = x0 + (x1 - x0) * i / 4.0, fy = y0 + (y1 - y0) * i / 4.0;
    const double vx = logX ? std::pow(10.0, fx) : fx, vy = logY ? std::pow(10.0, fy) : fy;
    o << "<text x=\"" << px(vx) << "\" y=\"" << kH - kBottom + 18 << "\" text-anchor=\"middle\">" << tickText(vx) << "</text>\n";
    o << "<text x=\"" << kLeft - 6 << "\" y=\"" << py(vy) + 4 << "\" text-anchor=\"end\">" << tickText(vy) << "</text>\n";
    o << "<line x1=\"" << kLeft << "\" x2=\"" << kW - kRight << "\" y1=\"" << py(vy) << "\" y2=\"" << py(vy)
      << "\" stroke=\"#ddd\"/>\n";
  }
  o << "<text x=\"" << (kLeft + kW - kRight) / 2 << "\" y=\"" << kH - 20 << "\" text-anchor=\"middle\">"
    << escapeXml(xLabel) << (logX ? " (log)" : "") << "</text>\n";
  o << "<text transform=\"translate(18," << (kTop + kH - kBottom) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << escapeXml(yLabel) << (logY ? " (log)" : "") << "</text>\n";
  for (size_t s = 0; s < series.size(); ++s) {
    const char* color = kColors[s % 6];
    std::vector<std::pair<double, double>> pts = series[s].points;
    if (series[s].line && pts.size() > 1) {
      o << "<polyline fill=\"none\" stroke=\"" << color << "\" points=\"";
      for (const auto& [x, y] : pts) o << px(x) << "," << py(y) << " ";
      o << "\"/>\n";
    }
    for (const auto& [x, y] : pts)
      o << "<circle cx=\"" << px(x) << "\" cy=\"" << py(y) << "\" r=\"3.5\" fill=\"" << color << "\"/>\n";
    if (!series[s].label.empty())
      o << "<text x=\"" << kLeft + 10 << "\" y=\"" << kTop + 16 + 15 * static_cast<double>(s) << "\" fill=\"" << color
        << "\">" << escapeXml(series[s].label) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

void writeFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw OutputError(path.string() + ": cannot write the plot");
}

}  // namespace

std::vector<std::string> writeStudyPlots(const StudyDef& study, const std::string& dir,
                                         const std::vector<CaseResult>& rows, bool withObjective) {
  std::vector<std::string> written;
  const fs::path plots = fs::path(dir) / "plots";
  std::error_code ec;
  fs::create_directories(plots, ec);
  if (ec) throw OutputError(plots.string() + ": cannot create the folder: " + ec.message());
  const std::vector<std::string> columns = resultColumns(study, withObjective);
  for (size_t o = 0; o < study.outputs.size(); ++o) {
    for (size_t k = 0; k < study.vary.size(); ++k) {
      const VaryKey& key = study.vary[k];
      if (!key.numeric) continue;
      // With two keys, one line per value of the other; else one line through every case.
      std::map<std::string, Series> byOther;
      for (const CaseResult& r : rows) {
        if (k >= r.values.size() || !r.values[k].si || o >= r.outputs.size() || !r.outputs[o]) continue;
        std::string label;
        if (study.vary.size() == 2) {
          const size_t other = 1 - k;
          label = columns[1 + other] + " = " +
                  (r.values[other].si ? formatNumber(*r.values[other].si) : r.values[other].text);
        }
        byOther[label].label = label;
        byOther[label].points.emplace_back(*r.values[k].si, *r.outputs[o]);
      }
      if (byOther.empty()) continue;
      std::vector<Series> series;
      bool positive = true;
      for (auto& [label, s] : byOther) {
        std::sort(s.points.begin(), s.points.end());
        for (const auto& p : s.points) positive = positive && p.first > 0.0;
        s.line = study.vary.size() <= 2;  // with more keys the points scatter over the others
        series.push_back(s);
      }
      const fs::path file = plots / (safeName(study.outputs[o]) + "__vs__" + safeName(columns[1 + k]) + ".svg");
      writeFile(file, svgPlot(columns[1 + k], study.outputs[o], series, key.logScale && positive, false));
      written.push_back(file.string());
    }
  }
  if (withObjective) {
    Series each{"evaluation", {}, false}, best{"best so far", {}, true};
    double bestSoFar = std::numeric_limits<double>::infinity();
    std::vector<CaseResult> sorted = rows;
    std::sort(sorted.begin(), sorted.end(), [](const CaseResult& a, const CaseResult& b) { return a.number < b.number; });
    for (const CaseResult& r : sorted) {
      if (!r.objective || !(*r.objective > 0.0)) continue;
      each.points.emplace_back(r.number, *r.objective);
      bestSoFar = std::min(bestSoFar, *r.objective);
      best.points.emplace_back(r.number, bestSoFar);
    }
    if (!each.points.empty()) {
      const fs::path file = plots / "convergence.svg";
      writeFile(file, svgPlot("evaluation", "weighted mean squared relative error", {each, best}, false, true));
      written.push_back(file.string());
    }
  }
  return written;
}

}  // namespace app
