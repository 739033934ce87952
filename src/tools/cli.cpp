#include "cli.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace point_push {
namespace cli {

Options::Options(const std::vector<std::string>& args, const std::map<std::string, bool>& known) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), value;
    const size_t eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) value = name.substr(eq + 1), name = name.substr(0, eq);
    const auto it = known.find(name);
    if (it == known.end()) throw UsageError("unknown option --" + name + " (see --help)");
    if (it->second && !inline_value) {
      if (i + 1 >= args.size()) throw UsageError("option --" + name + " needs a value");
      value = args[++i];
    }
    if (values_.count(name)) throw UsageError("option --" + name + " given twice");
    values_[name] = value;
  }
}

std::string Options::text(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw UsageError("missing required option --" + name + " (see --help)");
  return it->second;
}

std::optional<std::string> Options::optionalText(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

double parseNumber(const std::string& name, const std::string& text, bool allow_inf) {
  double v;
  size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    throw UsageError("--" + name + ": '" + text + "' is not a number");
  }
  if (used != text.size()) throw UsageError("--" + name + ": '" + text + "' is not a number");
  if (std::isnan(v) || (std::isinf(v) && !(allow_inf && v > 0)))
    throw UsageError("--" + name + ": must be a finite number (got '" + text + "')");
  return v;
}

double Options::number(const std::string& name) const { return parseNumber(name, text(name)); }

std::optional<double> Options::optionalNumber(const std::string& name, bool allow_inf) const {
  const auto t = optionalText(name);
  if (!t) return std::nullopt;
  return parseNumber(name, *t, allow_inf);
}

std::optional<std::vector<double>> Options::optionalNumbers(const std::string& name) const {
  const auto t = optionalText(name);
  if (!t) return std::nullopt;
  std::vector<double> vals;
  std::stringstream ss(*t);
  std::string cell;
  while (std::getline(ss, cell, ',')) vals.push_back(parseNumber(name, cell));
  if (vals.empty() || t->back() == ',')
    throw UsageError("--" + name + ": expected comma-separated numbers (got '" + *t + "')");
  return vals;
}

std::optional<Eigen::VectorXd> Options::optionalList(const std::string& name, int n) const {
  auto vals = optionalNumbers(name);
  if (!vals) return std::nullopt;
  if (static_cast<int>(vals->size()) != n)
    throw UsageError("--" + name + ": expected " + std::to_string(n) +
                     " comma-separated numbers (got '" + *optionalText(name) + "')");
  return Eigen::Map<Eigen::VectorXd>(vals->data(), n);
}

void requirePositive(const std::string& name, double value) {
  if (!(value > 0.0)) throw UsageError("--" + name + ": must be > 0");
}

void requireNonNegative(const std::string& name, double value) {
  if (!(value >= 0.0)) throw UsageError("--" + name + ": must be >= 0");
}

void requireRange(const std::string& name, double value, double lo, double hi,
                  const std::string& unit) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << "--" << name << ": must be in [" << lo << ", " << hi << "]" << (unit.empty() ? "" : " ")
       << unit << " (got " << value << ")";
    throw UsageError(os.str());
  }
}

void requirePose(const std::string& name, const Eigen::Vector3d& pose) {
  std::ostringstream os;
  if (std::abs(pose.x()) > kMaxPosition || std::abs(pose.y()) > kMaxPosition)
    os << "--" << name << ": x and y must be within +-" << kMaxPosition << " m";
  else if (std::abs(pose.z()) > kMaxHeading)
    os << "--" << name << ": theta must be within +-" << kMaxHeading << " rad";
  else
    return;
  os << " (got " << pose.x() << "," << pose.y() << "," << pose.z() << ")";
  throw UsageError(os.str());
}

AtomicFile::AtomicFile(const std::string& path) : path_(path), tmp_(path + ".partial") {
  out_.open(tmp_);
  if (!out_) throw UsageError(path + ": cannot be written");
  out_.precision(10);
}

AtomicFile::~AtomicFile() {
  if (!done_) {
    out_.close();
    std::remove(tmp_.c_str());
  }
}

void AtomicFile::commit() {
  out_.close();
  if (!out_ || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_.c_str());
    throw UsageError(path_ + ": cannot be written");
  }
  done_ = true;
}

void makeDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw UsageError(dir + ": cannot create the directory");
}

std::string csvNumber(double v, int precision) {
  if (!std::isfinite(v)) return "nan";
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  if (v == 0.0) v = 0.0;  // no "-0"
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace cli
}  // namespace point_push
