#include "point_push/util/yaml_fields.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace point_push {

double yamlNumber(const YAML::Node& n, const std::string& field) {
  if (!n || n.IsNull()) throw FieldError(field + ": missing");
  if (!n.IsScalar()) throw FieldError(field + ": must be a number");
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw FieldError(field + ": must be a number (got '" + n.Scalar() + "')");
  }
  if (!std::isfinite(v)) throw FieldError(field + ": must be a finite number (got '" + n.Scalar() + "')");
  return v;
}

double yamlNumber(const YAML::Node& n, const std::string& field, double fallback) {
  return n ? yamlNumber(n, field) : fallback;
}

int yamlInt(const YAML::Node& n, const std::string& field, int fallback) {
  if (!n) return fallback;
  const double v = yamlNumber(n, field);
  if (v != std::floor(v) || std::abs(v) > 1e9) throw FieldError(field + ": must be a whole number (got '" + n.Scalar() + "')");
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

void yamlRejectUnknown(const YAML::Node& n, const std::set<std::string>& known, const std::string& where) {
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
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FieldError(origin + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FieldError(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace point_push
