#include "point_push/mechanics/pusher_path.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace point_push {

PusherPath::PusherPath(std::vector<double> t, std::vector<Eigen::Vector2d> p)
    : t_(std::move(t)), p_(std::move(p)) {
  if (t_.size() != p_.size()) throw PathError("pusher path: times and positions differ in number");
  if (t_.size() < 2) throw PathError("pusher path: at least 2 samples are needed");
  for (size_t i = 0; i < t_.size(); ++i) {
    if (!std::isfinite(t_[i]) || !p_[i].allFinite())
      throw PathError("pusher path: sample " + std::to_string(i) + " is not finite");
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw PathError("pusher path: sample " + std::to_string(i) + " is out of time order");
  }
  // Natural cubic spline: tridiagonal system for the knot second derivatives (Thomas algorithm).
  const size_t n = t_.size();
  m_.assign(n, Eigen::Vector2d::Zero());
  if (n < 3) return;
  std::vector<double> c(n, 0.0);
  std::vector<Eigen::Vector2d> d(n, Eigen::Vector2d::Zero());
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
    const Eigen::Vector2d rhs = 6.0 * ((p_[i + 1] - p_[i]) / h1 - (p_[i] - p_[i - 1]) / h0);
    const double diag = 2.0 * (h0 + h1) - h0 * c[i - 1];
    c[i] = h1 / diag;
    d[i] = (rhs - h0 * d[i - 1]) / diag;
  }
  for (size_t i = n - 2; i >= 1; --i) {
    m_[i] = d[i] - c[i] * m_[i + 1];
    if (i == 1) break;
  }
}

void PusherPath::evaluate(double t, Eigen::Vector2d& p, Eigen::Vector2d& v,
                          Eigen::Vector2d& a) const {
  t = std::clamp(t, t_.front(), t_.back());
  size_t i = std::upper_bound(t_.begin(), t_.end(), t) - t_.begin();
  i = std::clamp<size_t>(i, 1, t_.size() - 1) - 1;
  const double h = t_[i + 1] - t_[i];
  const double A = (t_[i + 1] - t) / h, B = (t - t_[i]) / h;
  p = A * p_[i] + B * p_[i + 1] +
      ((A * A * A - A) * m_[i] + (B * B * B - B) * m_[i + 1]) * h * h / 6.0;
  v = (p_[i + 1] - p_[i]) / h +
      ((1.0 - 3.0 * A * A) * m_[i] + (3.0 * B * B - 1.0) * m_[i + 1]) * h / 6.0;
  a = A * m_[i] + B * m_[i + 1];
}

PusherPath PusherPath::window(double t0, double t1) const {
  if (!(t0 >= t_.front() && t1 <= t_.back() && t1 > t0))
    throw PathError("pusher path: the window [" + std::to_string(t0) + ", " + std::to_string(t1) +
                    "] s is not inside the path's times");
  std::vector<double> t{t0};
  std::vector<Eigen::Vector2d> p;
  Eigen::Vector2d q, v, a;
  evaluate(t0, q, v, a);
  p.push_back(q);
  // Knots closer than 1 us to an end would make a near-singular spline interval.
  for (size_t i = 0; i < t_.size(); ++i)
    if (t_[i] > t0 + 1e-6 && t_[i] < t1 - 1e-6) t.push_back(t_[i]), p.push_back(p_[i]);
  evaluate(t1, q, v, a);
  t.push_back(t1);
  p.push_back(q);
  return PusherPath(std::move(t), std::move(p));
}

TimedLog readTimedLog(const std::string& path, const std::vector<std::string>& columns,
                      double hold_time, PathLogReport* report) {
  std::ifstream in(path);
  std::string header = "t";
  for (const auto& c : columns) header += "," + c;
  if (!in) throw PathError(path + ": cannot be read");
  std::string line;
  if (!std::getline(in, line))
    throw PathError(path + ": empty file (expected header " + header + ")");
  line.erase(
      std::remove_if(line.begin(), line.end(), [](char ch) { return ch == ' ' || ch == '\r'; }),
      line.end());
  if (line != header)
    throw PathError(path + ":1: header must be '" + header + "' (got '" + line + "')");
  const int n = static_cast<int>(columns.size()) + 1;
  const std::string where = path + ":";
  PathLogReport r;
  TimedLog log;
  std::vector<double>& t = log.t;
  std::vector<Eigen::VectorXd>& p = log.values;
  int lineno = 1, previous_line = 0;
  double run_start = 0.0;  // [s] when the values of the last sample kept were first logged
  bool held = false;       // the last line read repeated the last sample kept (dropped)
  double held_time = 0.0;  // [s] its time
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::stringstream ss(line);
    std::string cell;
    Eigen::VectorXd vals(n);
    int k = 0;
    while (std::getline(ss, cell, ',')) {
      if (k >= n)
        throw PathError(where + std::to_string(lineno) + ": more than " + std::to_string(n) +
                        " columns");
      try {
        size_t used = 0;
        vals[k] = std::stod(cell, &used);
        if (cell.find_first_not_of(" \t\r", used) != std::string::npos)
          throw std::invalid_argument(cell);
      } catch (const std::exception&) {
        throw PathError(where + std::to_string(lineno) + ": '" + cell + "' is not a number");
      }
      if (!std::isfinite(vals[k]))
        throw PathError(where + std::to_string(lineno) + ": value is not finite");
      ++k;
    }
    if (k != n)
      throw PathError(where + std::to_string(lineno) + ": expected " + std::to_string(n) +
                      " columns " + header);
    ++r.samples;
    const Eigen::VectorXd value = vals.tail(n - 1);
    const double last_time = held ? held_time : (t.empty() ? -INFINITY : t.back());
    if (!t.empty() && vals[0] == last_time) {
      if (value == p.back()) {  // the same line again
        ++r.duplicates;
        continue;
      }
      throw PathError(where + std::to_string(lineno) + ": a second sample at time " +
                      std::to_string(vals[0]) + " s (line " + std::to_string(previous_line) +
                      " has another)");
    }
    if (!t.empty() && !(vals[0] > last_time))
      throw PathError(where + std::to_string(lineno) + ": time " + std::to_string(vals[0]) +
                      " s is not after the previous line's (out of time order)");
    previous_line = lineno;
    if (!t.empty() && value == p.back()) {  // the values held: a repeat, or a standstill
      held = true;
      held_time = vals[0];
      ++r.repeats;
      continue;
    }
    if (held && held_time - run_start >= hold_time) {  // it stood: its last sample is kept too
      t.push_back(held_time);
      p.push_back(p.back());
      --r.repeats;
    }
    held = false;
    t.push_back(vals[0]);
    p.push_back(value);
    run_start = vals[0];
  }
  if (held) {  // the log ends standing: it lasts as long as the log
    t.push_back(held_time);
    p.push_back(p.back());
    --r.repeats;
  }
  if (t.size() < 2) throw PathError(path + ": at least 2 samples are needed");
  for (size_t i = 1; i < t.size(); ++i)
    if (t[i] - t[i - 1] > r.largest_gap)
      r.largest_gap = t[i] - t[i - 1], r.largest_gap_time = t[i - 1];
  if (report) *report = r;
  return log;
}

PusherPath PusherPath::fromCsv(const std::string& path, PathLogReport* report) {
  TimedLog log = readTimedLog(path, {"x", "y"}, kHoldTime, report);
  std::vector<Eigen::Vector2d> p;
  p.reserve(log.values.size());
  for (const auto& v : log.values) p.emplace_back(v(0), v(1));
  return PusherPath(std::move(log.t), std::move(p));
}

}  // namespace point_push
