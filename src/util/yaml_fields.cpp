#include "point_push/util/yaml_fields.h"

#include <cmath>
#include <set>
#include <vector>

#include "point_push/util/files.h"

namespace point_push {
namespace {

std::string childPath(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

// yaml-cpp keeps every pair of a mapping, duplicates included, and node[key] answers with the
// first: a repeated key would be silently ignored. Walks the whole tree (yaml-cpp bounds its
// depth).
void rejectDuplicateKeys(const YAML::Node& n, const std::string& where) {
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string key =
          kv.first.IsScalar() ? kv.first.Scalar() : std::string("<complex key>");
      if (kv.first.IsScalar() && !seen.insert(key).second)
        throw FieldError(childPath(where, key) + ": duplicate key (line " +
                         std::to_string(kv.first.Mark().line + 1) +
                         "; each field may be given once)");
      rejectDuplicateKeys(kv.second, childPath(where, key));
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      rejectDuplicateKeys(n[i], where + "[" + std::to_string(i) + "]");
  }
}

}  // namespace

double yamlNumber(const YAML::Node& n, const std::string& field) {
  if (!n || n.IsNull()) throw FieldError(field + ": missing");
  if (!n.IsScalar()) throw FieldError(field + ": must be a number");
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw FieldError(field + ": must be a number (got '" + n.Scalar() + "')");
  }
  if (!std::isfinite(v))
    throw FieldError(field + ": must be a finite number (got '" + n.Scalar() + "')");
  return v;
}

double yamlNumber(const YAML::Node& n, const std::string& field, double fallback) {
  return n ? yamlNumber(n, field) : fallback;
}

int yamlInt(const YAML::Node& n, const std::string& field, int fallback) {
  if (!n) return fallback;
  const double v = yamlNumber(n, field);
  if (v != std::floor(v) || std::abs(v) > 1e9)
    throw FieldError(field + ": must be a whole number (got '" + n.Scalar() + "')");
  return static_cast<int>(v);
}

std::string yamlString(const YAML::Node& n, const std::string& field, const std::string& fallback) {
  if (!n) return fallback;
  if (!n.IsScalar()) throw FieldError(field + ": must be a string");
  return n.Scalar();
}

Eigen::VectorXd yamlNumbers(const YAML::Node& n, const std::string& field, int size) {
  if (!n) throw FieldError(field + ": missing");
  if (!n.IsSequence() || static_cast<int>(n.size()) != size)
    throw FieldError(field + ": must be a list of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v(i) = yamlNumber(n[i], field + "[" + std::to_string(i) + "]");
  return v;
}

void yamlRejectUnknown(const YAML::Node& n, const std::set<std::string>& known,
                       const std::string& where) {
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      throw FieldError(where + key + ": unknown field (known: " + names + ")");
    }
  }
}

YAML::Node yamlLoad(const std::string& text, const std::string& origin) {
  std::vector<YAML::Node> docs;
  try {
    // LoadAll, not Load: Load reads the first document and silently drops the rest.
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw FieldError(origin + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " +
                     e.msg);
  }
  if (docs.size() > 1)
    throw FieldError(origin + ": holds " + std::to_string(docs.size()) +
                     " YAML documents (separated by '---'); expected one");
  const YAML::Node root = docs.empty() ? YAML::Node() : docs.front();
  try {
    rejectDuplicateKeys(root, "");
  } catch (const FieldError& e) {
    throw FieldError(origin + ": " + e.what());
  }
  return root;
}

std::string readTextFile(const std::string& path) {
  try {
    return readFileBounded(path, kMaxConfigFileBytes);
  } catch (const FileError& e) {
    throw FieldError(e.what());
  }
}

}  // namespace point_push
