// Every mesh asset in meshes/ loads closed and outward-oriented, in mm, at a plausible size.
#include <filesystem>

#include <gtest/gtest.h>

#include "machine/mesh_import.h"

namespace machine {
namespace {

TEST(MeshAssets, EveryStlIsClosedOutwardAndSmall) {
  const std::filesystem::path dir = std::filesystem::path(AGRIDEM_SOURCE_DIR) / "meshes";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".stl") continue;
    SCOPED_TRACE(entry.path().string());
    ++count;
    EXPECT_LT(std::filesystem::file_size(entry.path()), 200u * 1024u);
    MeshImportReport report;
    const TriangleMesh mesh =
        importMesh(entry.path().string(), {.unitToMetre = 0.001, .requireClosed = true}, &report);
    EXPECT_TRUE(report.closed);
    EXPECT_GT(report.signedVolume, 0.0);
    EXPECT_EQ(report.degenerateTriangleCount, 0);
    EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
    const double size = (report.boundsMax - report.boundsMin).maxCoeff();
    EXPECT_GT(size, 0.005);  // parts from 5 mm ...
    EXPECT_LT(size, 1.5);    // ... to 1.5 m
    const MassProperties p = computeMassProperties(mesh, 7850.0);
    EXPECT_GT(p.mass, 0.0);
  }
  EXPECT_GE(count, 9);
}

}  // namespace
}  // namespace machine
