// Small helpers shared by the subcommands of the point_push tool: option parsing with clear errors,
// and output files that appear whole or not at all.
#pragma once

#include <Eigen/Core>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "point_push/util/error.h"

namespace point_push {
namespace cli {

/// A user error: printed as one line on stderr, exit code 2.
class UsageError : public Error {
 public:
  using Error::Error;
};

/// `--name value` options and `--flag`s after the subcommand. Unknown options are an error.
class Options {
 public:
  /// `known` maps each option name (without --) to true if it takes a value.
  Options(const std::vector<std::string>& args, const std::map<std::string, bool>& known);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string text(const std::string& name) const;  // required
  std::optional<std::string> optionalText(const std::string& name) const;
  /// A finite number (or "inf" where allow_inf); `what` says what it must be, e.g. "> 0".
  double number(const std::string& name) const;
  std::optional<double> optionalNumber(const std::string& name, bool allow_inf = false) const;
  /// Comma-separated list of one or more finite numbers, e.g. --grid-x -1,-0.7.
  std::optional<std::vector<double>> optionalNumbers(const std::string& name) const;
  /// Comma-separated list of exactly n finite numbers, e.g. --start X,Y,THETA.
  std::optional<Eigen::VectorXd> optionalList(const std::string& name, int n) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

/// Parses a number for option `name`; throws UsageError naming it.
double parseNumber(const std::string& name, const std::string& text, bool allow_inf = false);

/// Requires value > 0 (or >= 0) with a message naming the option.
void requirePositive(const std::string& name, double value);
void requireNonNegative(const std::string& name, double value);
/// Requires lo <= value <= hi: "--name: must be in [lo, hi] unit (got value)".
void requireRange(const std::string& name, double value, double lo, double hi,
                  const std::string& unit);

/// Ranges of the options the commands share, stated in their --help. Far wider than any push of
/// the thesis, narrow enough that nothing downstream overflows or runs for hours: a start at
/// 1e300 m or a speed of 1e300 m/s made the feedback table's geometry overflow (SIGFPE).
constexpr double kMaxPosition = 1e3;     ///< [m] |x|, |y| of --start and --goal
constexpr double kMaxHeading = 100.0;    ///< [rad] |theta| of --start and --goal
constexpr double kMinSpeed = 1e-3;       ///< [m/s] a pushing speed, as a feedback table's
constexpr double kMaxSpeed = 10.0;       ///< [m/s]
constexpr double kMaxDuration = 3600.0;  ///< [s] simulated time of one run
constexpr double kMaxOutputRows = 1e6;   ///< rows of one output CSV (duration / dt)

/// Requires a pose X,Y,THETA within kMaxPosition and kMaxHeading, naming the option.
void requirePose(const std::string& name, const Eigen::Vector3d& pose);

/// Writes to `path` through a temporary file renamed on commit(); a destroyed, uncommitted file
/// leaves nothing behind, so an error never leaves a partial output.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  std::ostream& stream() { return out_; }
  void commit();

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool done_ = false;
};

/// Creates a directory (and parents); UsageError if it cannot.
void makeDirectory(const std::string& dir);

/// A number for a CSV cell: `precision` significant digits, "nan" when not finite.
std::string csvNumber(double v, int precision = 10);
/// A number for JSON: 10 significant digits, null when not finite, never "-0".
std::string jsonNumber(double v);
/// A JSON string literal: quotes, backslashes and control characters escaped.
std::string jsonString(const std::string& s);

}  // namespace cli
}  // namespace point_push
