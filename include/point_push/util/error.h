// The error vocabulary: every exception the core and the tools throw for bad input or for a
// computation that cannot be done is a point_push::Error, of one type per area, so that a caller
// can tell them apart and main() or a node can catch the base once. what() is one line that names
// what is wrong ("<field or file>: <what>"); status results (a plan that misses its goal, a track
// that is lost) are returned, not thrown.
#pragma once

#include <stdexcept>

namespace point_push {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// util/
/// A bad field of a YAML file or parameter; what() is "<field>: <what is wrong>".
class FieldError : public Error {
 public:
  using Error::Error;
};
/// A file that cannot be read as an input; what() is "<path>: <what is wrong>".
class FileError : public Error {
 public:
  using Error::Error;
};

// mechanics/
/// A body description that is incomplete or physically impossible, or a model input (contact
/// friction, a driven segment, a disturbance) that is out of its range. what() names the
/// offending field, e.g. "supports[2].mu: must be >= 0 (got -0.1)".
class BodyError : public Error {
 public:
  using Error::Error;
};
/// An unreadable or malformed pusher path; what() names the file and line.
class PathError : public Error {
 public:
  using Error::Error;
};
/// The angular velocity of the transient from omega = 0 grows without bound.
class NoSteadyStateError : public Error {
 public:
  using Error::Error;
};

// planning/
/// A planner, Dubins or Nelder-Mead input out of its range (the plan's own outcome is a status).
class PlanningError : public Error {
 public:
  using Error::Error;
};

// control/
/// Building, loading, saving or checking a feedback table.
class TableError : public Error {
 public:
  using Error::Error;
};
/// A pushing law's, the supervisor's, the estimator's or the table builder's input or resources.
class ControlError : public Error {
 public:
  using Error::Error;
};

// perception/
/// Tracker parameters out of their ranges.
class PerceptionError : public Error {
 public:
  using Error::Error;
};

// sim/
/// The simulated world or the laser model cannot be built or driven as asked.
class SimError : public Error {
 public:
  using Error::Error;
};

// identify/
/// The friction identification's parameters, or a fit that found no usable solution.
class IdentifyError : public Error {
 public:
  using Error::Error;
};

}  // namespace point_push
