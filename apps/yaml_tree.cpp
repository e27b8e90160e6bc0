// yaml-cpp -> YamlNode, includes and merging.
#include "apps/yaml_tree.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace app {
namespace {

namespace fs = std::filesystem;

YamlNode convert(const YAML::Node& node, const std::string& file) {
  YamlNode out;
  out.file = file;
  out.line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      out.kind = YamlNode::Kind::Scalar;
      out.scalar = node.Scalar();
      break;
    case YAML::NodeType::Sequence:
      out.kind = YamlNode::Kind::Sequence;
      for (const YAML::Node& item : node) out.items.push_back(convert(item, file));
      break;
    case YAML::NodeType::Map:
      out.kind = YamlNode::Kind::Map;
      for (const auto& kv : node) {
        YamlNode value = convert(kv.second, file);
        // A key with no value ("key:") has no mark of its own; use the key's line.
        if (value.kind == YamlNode::Kind::Null) value.line = kv.first.Mark().line + 1;
        out.entries.emplace_back(kv.first.Scalar(), std::move(value));
      }
      break;
    default:
      out.kind = YamlNode::Kind::Null;
      break;
  }
  return out;
}

// Merges `over` into `base`: maps key by key, anything else replaces.
void mergeInto(YamlNode& base, const YamlNode& over) {
  if (base.kind != YamlNode::Kind::Map || over.kind != YamlNode::Kind::Map) {
    base = over;
    return;
  }
  for (const auto& [key, value] : over.entries) {
    bool found = false;
    for (auto& [baseKey, baseValue] : base.entries) {
      if (baseKey == key) {
        mergeInto(baseValue, value);
        found = true;
        break;
      }
    }
    if (!found) base.entries.emplace_back(key, value);
  }
}

YamlDocument loadImpl(const std::string& text, const std::string& name, const std::string& baseDir,
                      std::vector<std::string>& errors, std::vector<std::string>& stack);

YamlDocument loadFileImpl(const std::string& path, const std::string& label,
                          std::vector<std::string>& errors, std::vector<std::string>& stack) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    errors.push_back(label + ": cannot read the file");
    return {};
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return loadImpl(buffer.str(), label, fs::path(path).parent_path().string(), errors, stack);
}

YamlDocument loadImpl(const std::string& text, const std::string& name, const std::string& baseDir,
                      std::vector<std::string>& errors, std::vector<std::string>& stack) {
  YamlDocument doc;
  doc.sources.emplace_back(name, text);
  YAML::Node yaml;
  try {
    yaml = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    errors.push_back(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    return doc;
  }
  YamlNode root = convert(yaml, name);
  if (root.kind == YamlNode::Kind::Null) {
    root.kind = YamlNode::Kind::Map;
    root.line = 1;
  }
  if (root.kind != YamlNode::Kind::Map) {
    errors.push_back(name + ":" + std::to_string(root.line) +
                     ": the scenario must be a map of keys (materials:, parts:, solver:, ...)");
    doc.root = root;
    return doc;
  }
  // Includes first, in the order listed; then this file over them.
  YamlNode merged;
  merged.kind = YamlNode::Kind::Map;
  merged.file = name;
  merged.line = 1;
  std::vector<std::pair<std::string, YamlNode>> ownEntries;
  for (const auto& [key, value] : root.entries) {
    if (key != "include") {
      ownEntries.emplace_back(key, value);
      continue;
    }
    std::vector<const YamlNode*> names;
    if (value.kind == YamlNode::Kind::Scalar) names.push_back(&value);
    else if (value.kind == YamlNode::Kind::Sequence)
      for (const YamlNode& item : value.items) names.push_back(&item);
    for (const YamlNode* n : names) {
      if (n->kind != YamlNode::Kind::Scalar || n->scalar.empty()) {
        errors.push_back(name + ":" + std::to_string(n->line) + ": include = " + n->brief() +
                         ": must be a file name or a list of file names");
        continue;
      }
      const fs::path target = baseDir.empty() ? fs::path(n->scalar) : fs::path(baseDir) / n->scalar;
      const std::string label = target.lexically_normal().string();
      std::error_code ec;
      const std::string canonical = fs::weakly_canonical(target, ec).string();
      bool cycle = false;
      for (const std::string& s : stack) cycle = cycle || s == canonical;
      if (cycle) {
        errors.push_back(name + ":" + std::to_string(n->line) + ": include = " + n->scalar +
                         ": include cycle (the file includes itself)");
        continue;
      }
      if (!fs::is_regular_file(target)) {
        errors.push_back(name + ":" + std::to_string(n->line) + ": include = " + n->scalar +
                         ": file not found (" + label + ")");
        continue;
      }
      stack.push_back(canonical);
      YamlDocument sub = loadFileImpl(target.string(), label, errors, stack);
      stack.pop_back();
      mergeInto(merged, sub.root);
      for (auto& s : sub.sources) doc.sources.push_back(std::move(s));
    }
    if (value.kind != YamlNode::Kind::Scalar && value.kind != YamlNode::Kind::Sequence)
      errors.push_back(name + ":" + std::to_string(value.line) + ": include = " + value.brief() +
                       ": must be a file name or a list of file names");
  }
  YamlNode own = root;
  own.entries = std::move(ownEntries);
  mergeInto(merged, own);
  merged.file = name;
  merged.line = 1;
  doc.root = std::move(merged);
  return doc;
}

}  // namespace

const YamlNode* YamlNode::find(const std::string& key) const {
  for (const auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}

std::string YamlNode::brief() const {
  switch (kind) {
    case Kind::Scalar: return scalar;
    case Kind::Sequence: {
      std::string out = "[";
      for (size_t i = 0; i < items.size(); ++i) {
        if (i > 0) out += ", ";
        out += items[i].kind == Kind::Scalar ? items[i].scalar : items[i].brief();
        if (out.size() > 60) {
          out += ", ...";
          break;
        }
      }
      return out + "]";
    }
    case Kind::Map: return "{...}";
    case Kind::Null: return "(empty)";
  }
  return "";
}

YamlDocument loadYamlDocument(const std::string& path, std::vector<std::string>& errors) {
  std::vector<std::string> stack;
  std::error_code ec;
  stack.push_back(fs::weakly_canonical(path, ec).string());
  return loadFileImpl(path, path, errors, stack);
}

YamlDocument loadYamlText(const std::string& text, const std::string& name,
                          const std::string& baseDir, std::vector<std::string>& errors) {
  std::vector<std::string> stack;
  return loadImpl(text, name, baseDir, errors, stack);
}

}  // namespace app
