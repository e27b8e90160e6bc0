// summary.json, curve CSV, XDMF index.
#include "apps/output_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "apps/output_folder.h"
#include "apps/output_h5.h"

namespace app {
namespace {

// Writes `text` to path + ".tmp" and renames it over `path`; on any error the temporary file
// is removed and the message gives the system's reason (errno text).
void writeAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(path + ": cannot create the file: " + errnoText(errno));
  registerTemporaryFile(tmp);
  auto fail = [&](const std::string& what, int err) {
    ::unlink(tmp.c_str());
    unregisterTemporaryFile(tmp);
    throw OutputError(path + ": " + what + ": " + errnoText(err));
  };
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      fail("cannot write the file", err);
    }
    done += static_cast<size_t>(n);
  }
  // close() reports errors of delayed writes (NFS, quotas).
  if (::close(fd) != 0) fail("cannot write the file", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename the temporary file into place", errno);
  unregisterTemporaryFile(tmp);
}

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

}  // namespace

std::string jsonEscape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out;
}

namespace {

// `entries` as the members of a JSON object, two spaces per level of `depth`.
void writeJsonObject(std::ostream& out, const std::vector<SummaryValue>& entries, int depth) {
  const std::string indent(static_cast<size_t>(2 * depth), ' ');
  out << "{\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const SummaryValue& e = entries[i];
    out << indent << "  \"" << jsonEscape(e.key) << "\": ";
    if (e.isObject) writeJsonObject(out, e.members, depth + 1);
    else if (e.text) out << "\"" << jsonEscape(*e.text) << "\"";
    else if (e.number) out << number(*e.number);
    else out << "null";
    out << (i + 1 < entries.size() ? ",\n" : "\n");
  }
  out << indent << "}";
}

}  // namespace

void writeSummaryJson(const std::string& path, const std::vector<SummaryValue>& entries) {
  std::ostringstream out;
  writeJsonObject(out, entries, 0);
  out << "\n";
  writeAtomically(path, out.str());
}

void writeCurveCsv(const std::string& path, const std::vector<std::string>& header,
                   const std::vector<std::vector<double>>& rows) {
  std::ostringstream out;
  for (size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
  out << "\n" << std::setprecision(10);
  for (const auto& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << row[i];
    out << "\n";
  }
  writeAtomically(path, out.str());
}

void writeXdmf(const std::string& path, const XdmfLayout& l) {
  std::ostringstream x;
  const std::string& h5 = l.h5FileName;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  x << "  <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const size_t frames = l.frameTimes.size();
  // A hyperslab picks frame f out of a (frames, n, 3) dataset.
  auto slab = [&](size_t f, const std::string& dataset, int n, int width, const char* type, int precision) {
    std::ostringstream s;
    s << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << n << " " << width << "\" Type=\"HyperSlab\">"
      << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << f << " 0 0 1 1 1 1 " << n << " " << width << "</DataItem>"
      << "<DataItem Dimensions=\"" << frames << " " << n << " " << width << "\" NumberType=\"" << type
      << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << h5 << ":" << dataset << "</DataItem></DataItem>";
    return s.str();
  };
  for (size_t f = 0; f < frames; ++f) {
    x << "   <Grid Name=\"frame" << f << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    x << "    <Time Value=\"" << number(l.frameTimes[f]) << "\"/>\n";
    if (l.hasParticles && l.sphereCount > 0) {
      const int n = l.sphereCount;
      x << "    <Grid Name=\"spheres\" GridType=\"Uniform\">\n";
      x << "     <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n";
      x << "     <Geometry GeometryType=\"XYZ\">" << slab(f, "/frames/sphere_position", n, 3, "Float", 8) << "</Geometry>\n";
      x << "     <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"" << n
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":/particles/sphere_radius</DataItem></Attribute>\n";
      x << "     <Attribute Name=\"type\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"" << n
        << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":/particles/sphere_type</DataItem></Attribute>\n";
      x << "     <Attribute Name=\"particle\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"" << n
        << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":/particles/sphere_particle</DataItem></Attribute>\n";
      x << "    </Grid>\n";
    }
    for (const auto& [name, counts] : l.bodies) {
      const auto [nv, nt] = counts;
      if (nv == 0 || nt == 0) continue;
      x << "    <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n";
      x << "     <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << nt << "\"><DataItem Dimensions=\"" << nt
        << " 3\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":/bodies/" << name
        << "/triangles</DataItem></Topology>\n";
      x << "     <Geometry GeometryType=\"XYZ\">" << slab(f, "/frames/bodies/" + name, nv, 3, "Float", 8) << "</Geometry>\n";
      x << "    </Grid>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  writeAtomically(path, x.str());
}

}  // namespace app
