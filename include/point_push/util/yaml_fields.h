// Strict readers of YAML configuration fields (yaml-cpp): a missing, mistyped, non-finite or
// unknown field is an error that names it ("laser.noise_sigma: must be a number (got 'x')").
// Used by every configuration file (the body's turns FieldError into its BodyError).
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {

/// A finite number.
double yamlNumber(const YAML::Node& n, const std::string& field);
/// `n` if present, else `fallback`.
double yamlNumber(const YAML::Node& n, const std::string& field, double fallback);
/// A whole number.
int yamlInt(const YAML::Node& n, const std::string& field, int fallback);
std::string yamlString(const YAML::Node& n, const std::string& field, const std::string& fallback);
/// A list of exactly `size` finite numbers.
Eigen::VectorXd yamlNumbers(const YAML::Node& n, const std::string& field, int size);
/// Throws FieldError naming the first key of the mapping `n` that is not in `known`.
void yamlRejectUnknown(const YAML::Node& n, const std::set<std::string>& known,
                       const std::string& where);
/// Parses `text`, which must hold at most one YAML document, with no key repeated in any mapping.
/// A syntax error is a FieldError "<origin>: malformed YAML at line L: ...", a second document
/// "<origin>: holds 2 YAML documents ...", a repeated key "<origin>: <field>: duplicate key ...".
YAML::Node yamlLoad(const std::string& text, const std::string& origin);
/// The whole file (a regular file of at most kMaxConfigFileBytes, util/files.h), or FieldError
/// "<path>: <what is wrong>" (does not exist, is a directory, is too large, ...).
std::string readTextFile(const std::string& path);

}  // namespace point_push
