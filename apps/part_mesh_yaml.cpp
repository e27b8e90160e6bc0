// `parts.<name>.mesh` / `meshes` / `unit`: the files a part is made of and where each goes in
// the part frame.
#include "apps/part_mesh_yaml.h"

#include <cctype>
#include <filesystem>
#include <optional>

namespace app::yaml_detail {

namespace {

namespace fs = std::filesystem;

// A mesh file's length unit: "mm" (read as 1 mm) or a length such as "25.4 mm"; > 0.
std::optional<double> readMeshUnit(const YamlNode& u, const std::string& path, Problems& problems) {
  const bool bareUnit = u.kind == Kind::Scalar && !u.scalar.empty() &&
                        !std::isdigit(static_cast<unsigned char>(u.scalar[0])) && u.scalar[0] != '.' &&
                        u.scalar[0] != '-';
  std::string error;
  std::optional<double> x;
  if (u.kind == Kind::Scalar) x = parseQuantityAs(bareUnit ? "1 " + u.scalar : u.scalar, dim::kLength, error);
  else error = "must be a length unit such as mm";
  if (x && *x <= 0.0) {
    x.reset();
    error = "must be > 0";
  }
  if (!x) problems.addValue(u, path, error);
  return x;
}

// The file named by `node`, resolved: relative to the file that names it (an included file's
// meshes stay next to it; the main file's relative to `baseDir` when given).
std::string resolvedFile(const YamlNode& node, const std::string& rootFile, const std::string& baseDir) {
  fs::path file = node.scalar;
  if (file.is_relative()) {
    const fs::path base = node.file == rootFile && !baseDir.empty() ? fs::path(baseDir) : fs::path(node.file).parent_path();
    file = base / file;
  }
  return file.lexically_normal().string();
}

// The file of one item; false (and a problem) if `node` is not a file name.
bool readMeshFile(const YamlNode& node, const std::string& path, const std::string& rootFile,
                  const std::string& baseDir, Problems& problems, PartMeshSpec& item) {
  if (node.kind != Kind::Scalar || node.scalar.empty()) {
    problems.addValue(node, path, "must be a file name");
    return false;
  }
  item.asWritten = node.scalar;
  item.file = resolvedFile(node, rootFile, baseDir);
  item.ref = SourceRef{node.file, node.line, path};
  return true;
}

// Which of `mesh` and `meshes` counts when both are given in different files: the one an
// including file wrote replaces the included one's, as one key would. The main file includes
// every other; between two included files, the one merged later (its key comes later in the
// merged map: docs/scenarios.md, "Includes") wins.
bool listWins(const YamlNode& part, const YamlNode& one, const YamlNode& list, const std::string& rootFile) {
  if (list.file == rootFile) return true;
  if (one.file == rootFile) return false;
  for (const auto& [key, value] : part.entries) {
    if (key == "mesh") return true;  // `meshes` came after it
    if (key == "meshes") return false;
  }
  return true;
}

}  // namespace

void readPartMeshes(MapReader& r, const std::string& path, const std::string& rootFile, const std::string& baseDir,
                    Problems& problems, PartSpec& part) {
  const YamlNode* one = r.get("mesh");
  const YamlNode* list = r.get("meshes");
  const YamlNode* partUnitNode = r.get("unit");
  // The part's unit: that of `mesh:`, and of every item of `meshes:` that gives none.
  std::optional<double> partUnit;
  if (partUnitNode != nullptr) partUnit = readMeshUnit(*partUnitNode, path + ".unit", problems);
  // A key left without a value beside the other (`mesh: ~` over an included `mesh:`) is absent.
  if (one != nullptr && list != nullptr && one->kind == Kind::Null) one = nullptr;
  if (one != nullptr && list != nullptr && list->kind == Kind::Null) list = nullptr;
  if (one != nullptr && list != nullptr) {
    if (one->file == list->file) {
      problems.addValue(*one, path + ".mesh",
                        "give mesh (one file) or meshes (a list of files), not both (meshes at " + location(*list) + ")");
      return;
    }
    if (listWins(r.node(), *one, *list, rootFile)) one = nullptr;
    else list = nullptr;
  }
  if (one == nullptr && list == nullptr) {
    problems.add(r.node(), path + ".mesh", "missing required key (or meshes)");
    return;
  }
  if (one != nullptr) {
    PartMeshSpec item;
    const bool fileOk = readMeshFile(*one, path + ".mesh", rootFile, baseDir, problems, item);
    if (partUnitNode == nullptr) problems.add(r.node(), path + ".unit", "missing required key");
    item.unitToMetre = partUnit.value_or(0.0);  // 0: no mesh check with an unknown unit
    item.unitKey = path + ".unit";
    if (fileOk) part.meshes.push_back(item);
  } else if (list->kind != Kind::Sequence || list->items.empty()) {
    problems.addValue(*list, path + ".meshes",
                      "must be a list of meshes, e.g. [{mesh: arm.stl, unit: mm}, {mesh: blade.obj, unit: in}]");
  } else {
    for (std::size_t i = 0; i < list->items.size(); ++i) {
      const YamlNode& node = list->items[i];
      const std::string itemPath = path + ".meshes[" + std::to_string(i) + "]";
      if (node.kind != Kind::Map) {
        problems.addValue(node, itemPath, "must be a map {mesh: file, unit: mm, position: [...], rotation: {...}, scale: 1}");
        continue;
      }
      MapReader ir(node, itemPath, problems);
      PartMeshSpec item;
      bool ok = false;
      if (const YamlNode* file = ir.require("mesh")) ok = readMeshFile(*file, itemPath + ".mesh", rootFile, baseDir, problems, item);
      if (const YamlNode* u = ir.get("unit")) {
        item.unitToMetre = readMeshUnit(*u, itemPath + ".unit", problems).value_or(0.0);
        item.unitKey = itemPath + ".unit";
      } else if (partUnitNode != nullptr) {
        item.unitToMetre = partUnit.value_or(0.0);
        item.unitKey = path + ".unit";
      } else {
        problems.add(node, itemPath + ".unit", "missing required key (or parts." + part.name + ".unit for every item)");
        item.unitToMetre = 0.0;
      }
      item.scale = ir.quantity("scale", dim::kDimensionless, kPositive, 1.0);
      if (const YamlNode* rot = ir.get("rotation")) {
        const std::optional<dem::Quat> q = readOrientation(*rot, itemPath + ".rotation", problems);
        if (q) item.rotation = *q;
      }
      item.position = ir.vec3("position", dim::kLength, false).value_or(dem::Vec3::Zero());
      ir.finish();
      if (ok) part.meshes.push_back(item);
    }
  }
  if (!part.meshes.empty()) {
    const PartMeshSpec& first = part.meshes.front();
    part.meshFile = first.file;
    part.meshAsWritten = first.asWritten;
    part.unitToMetre = first.unitToMetre;
    part.meshRef = first.ref;
  } else {
    part.unitToMetre = 0.0;
  }
}

}  // namespace app::yaml_detail
