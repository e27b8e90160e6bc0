// Test helpers: a box as a TriangleMesh and writers for the small mesh files the tests read
// (STL ASCII and binary, OBJ, PLY), generated into a temporary folder per test.
#pragma once

#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "machine/mesh_import.h"

namespace machine::test {

/// Box [0, a] x [0, b] x [0, c] shifted by `origin` (any unit), 8 vertices, 12 outward triangles.
inline TriangleMesh makeBox(double a, double b, double c,
                            const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  TriangleMesh mesh;
  for (int k = 0; k < 8; ++k) {  // corner k has x = bit 0, y = bit 1, z = bit 2
    mesh.vertices.push_back(origin + Eigen::Vector3d((k & 1) ? a : 0.0, (k & 2) ? b : 0.0, (k & 4) ? c : 0.0));
  }
  mesh.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return mesh;
}

/// A fresh, empty folder under the system temp folder, named after the test and the process
/// (several builds' suites may run on one machine at once).
inline std::filesystem::path freshTempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("agridem_machine_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline Eigen::Vector3d normalOf(const TriangleMesh& m, const std::array<int, 3>& t) {
  const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
  const Eigen::Vector3d& b = m.vertices[static_cast<std::size_t>(t[1])];
  const Eigen::Vector3d& c = m.vertices[static_cast<std::size_t>(t[2])];
  const Eigen::Vector3d n = (b - a).cross(c - a);
  return n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : n;
}

inline void writeAsciiStl(const std::filesystem::path& path, const TriangleMesh& m) {
  std::ofstream out(path);
  out.precision(17);
  out << "solid test\n";
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d n = normalOf(m, t);
    out << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (const int i : t) {
      const Eigen::Vector3d& v = m.vertices[static_cast<std::size_t>(i)];
      out << "   vertex " << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid test\n";
}

inline void writeBinaryStl(const std::filesystem::path& path, const TriangleMesh& m) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = {};
  std::memcpy(header, "agridem test binary stl", 23);
  out.write(header, 80);
  const std::uint32_t count = static_cast<std::uint32_t>(m.triangles.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  const auto put = [&](const Eigen::Vector3d& v) {
    const float f[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    out.write(reinterpret_cast<const char*>(f), 12);
  };
  for (const auto& t : m.triangles) {
    put(normalOf(m, t));
    for (const int i : t) put(m.vertices[static_cast<std::size_t>(i)]);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

inline void writeObj(const std::filesystem::path& path, const TriangleMesh& m) {
  std::ofstream out(path);
  out.precision(17);
  for (const Eigen::Vector3d& v : m.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
  for (const auto& t : m.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << "\n";
}

inline void writePly(const std::filesystem::path& path, const TriangleMesh& m) {
  std::ofstream out(path);
  out.precision(17);
  out << "ply\nformat ascii 1.0\nelement vertex " << m.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Eigen::Vector3d& v : m.vertices) out << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
  for (const auto& t : m.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << "\n";
}

}  // namespace machine::test
