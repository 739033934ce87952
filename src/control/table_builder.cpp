#include "point_push/control/table_builder.h"

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <thread>

namespace point_push {

// The table file refuses more segments than a plan can have (FeedbackTable::load).
static_assert(kMaxTableSegments == kMaxPlanSegments,
              "feedback_table.h's kMaxTableSegments must follow the planner");

std::vector<Eigen::Vector3d> TableGrid::starts() const {
  std::vector<Eigen::Vector3d> out;
  std::vector<double> lines{x};
  lines.insert(lines.end(), more_x.begin(), more_x.end());
  for (double line : lines)
    for (int j = 0; j < orientations; ++j) {
      const double theta = orientations > 1 ? max_orientation * j / (orientations - 1) : 0.0;
      for (int k = 0; k < positions; ++k) {
        const double y = spacing * (k - 0.5 * (positions - 1));
        out.emplace_back(line, y, theta);
        if (mirror && theta > 0.0) out.emplace_back(line, -y, -theta);
      }
    }
  return out;
}

std::string TableGrid::describe() const {
  std::ostringstream os;
  os << "x " << x;
  for (double line : more_x) os << ", " << line;
  os << " m, " << positions << " x " << spacing << " m, " << orientations << " orientations to "
     << max_orientation << " rad" << (mirror ? ", mirrored" : "") << ", samples every "
     << sample_interval << " s";
  return os.str();
}

std::string TableGrid::validate() const {
  if (!std::isfinite(x)) return "grid x: must be finite";
  for (double line : more_x)
    if (!std::isfinite(line)) return "grid x: every line must be finite";
  if (positions < 1 || positions > 10000) return "grid positions: must be 1..10000";
  if (!(spacing > 0.0) || !std::isfinite(spacing)) return "grid spacing: must be > 0";
  // The starts become samples, which a table file keeps within kMaxTableCoordinate.
  if (std::abs(x) > kMaxTableCoordinate) return "grid x: must be within +-1000 m";
  for (double line : more_x)
    if (std::abs(line) > kMaxTableCoordinate) return "grid x: every line must be within +-1000 m";
  if (spacing * (positions - 1) / 2 > kMaxTableCoordinate)
    return "grid spacing: the starts must lie within +-1000 m (positions * spacing too large)";
  if (orientations < 1 || orientations > 10000) return "grid orientations: must be 1..10000";
  if (!(std::abs(max_orientation) <= M_PI)) return "grid max orientation: must be within [-pi, pi]";
  if (!(sample_interval > 0.0) || !std::isfinite(sample_interval))
    return "grid sample interval: must be > 0";
  return "";
}

namespace {

// Samples of one solved plan: the pose on the predicted path every `interval` seconds and the
// angle of the segment in force there.
std::vector<TableSample> samplePlan(const PlanResult& p, double interval) {
  std::vector<TableSample> out;
  const double segment = p.final_time / p.angles.size();
  double next_sample = 0.0;
  for (const Eigen::Vector4d& q : p.path) {  // (t, x, y, theta), one per RK4 step
    if (q(0) + 1e-9 < next_sample || q(0) >= p.final_time - 1e-9) continue;
    const size_t k = std::min(p.angles.size() - 1, static_cast<size_t>(q(0) / segment));
    out.push_back({q.segment<3>(1), p.angles[k]});
    next_sample += interval;
  }
  return out;
}

void writeAll(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w <= 0) _exit(3);
    p += w, n -= static_cast<size_t>(w);
  }
}

bool readAll(int fd, void* data, size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r <= 0) return false;
    p += r, n -= static_cast<size_t>(r);
  }
  return true;
}

}  // namespace

TableBuild buildTable(const Body& body, const PushTask& task, const TableGrid& grid,
                      const PlannerOptions& options, int threads,
                      const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string bad = grid.validate(); !bad.empty()) throw ControlError(bad);
  const std::vector<Eigen::Vector3d> starts = grid.starts();
  if (threads <= 0) threads = std::max(1u, std::thread::hardware_concurrency());
  // Worker processes, not threads: Debian's sequential MUMPS (under Ipopt) keeps global state and
  // is not thread-safe. Worker w plans starts w, w + W, ... and streams one record per start
  // through its pipe: int32 index, int32 sample count (-1: not solved), then the samples.
  threads = std::min<int>(threads, static_cast<int>(starts.size()));
  std::vector<int> fds;
  std::vector<pid_t> pids;
  for (int w = 0; w < threads; ++w) {
    int fd[2];
    if (::pipe(fd) != 0) throw ControlError("table build: cannot create a pipe");
    const pid_t pid = ::fork();
    if (pid < 0) throw ControlError("table build: cannot start a worker process");
    if (pid == 0) {
      ::close(fd[0]);
      const PushPlanner planner(body, options);
      for (size_t i = w; i < starts.size(); i += threads) {
        PlanRequest r;
        r.start = starts[i];
        r.task = task;
        const PlanResult p = planner.plan(r);
        const std::vector<TableSample> samples =
            p.success ? samplePlan(p, grid.sample_interval) : std::vector<TableSample>();
        const int32_t head[2] = {static_cast<int32_t>(i),
                                 p.success ? static_cast<int32_t>(samples.size()) : -1};
        writeAll(fd[1], head, sizeof head);
        for (const auto& c : samples) {
          const double v[4] = {c.pose(0), c.pose(1), c.pose(2), c.phi};
          writeAll(fd[1], v, sizeof v);
        }
      }
      _exit(0);
    }
    ::close(fd[1]);
    fds.push_back(fd[0]);
    pids.push_back(pid);
  }
  std::vector<std::vector<TableSample>> per_start(starts.size());
  std::vector<bool> solved(starts.size(), false), seen(starts.size(), false);
  std::vector<pollfd> polls;
  for (int fd : fds) polls.push_back({fd, POLLIN, 0});
  size_t done = 0, open = fds.size();
  bool broken = false;
  while (open > 0) {
    if (::poll(polls.data(), polls.size(), -1) < 0) continue;
    for (auto& p : polls) {
      if (p.fd < 0 || !(p.revents & (POLLIN | POLLHUP))) continue;
      int32_t head[2];
      if (!readAll(p.fd, head, sizeof head)) {
        ::close(p.fd), p.fd = -1, --open;
        continue;
      }
      if (head[0] < 0 || static_cast<size_t>(head[0]) >= starts.size()) {
        broken = true;
        ::close(p.fd), p.fd = -1, --open;
        continue;
      }
      for (int32_t k = 0; k < head[1]; ++k) {
        double v[4];
        if (!readAll(p.fd, v, sizeof v)) {
          broken = true;
          break;
        }
        per_start[head[0]].push_back({Eigen::Vector3d(v[0], v[1], v[2]), v[3]});
      }
      solved[head[0]] = head[1] >= 0;
      seen[head[0]] = true;
      ++done;
      if (progress) progress(static_cast<int>(done), static_cast<int>(starts.size()));
    }
  }
  for (pid_t pid : pids) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) broken = true;
  }
  if (broken || done != starts.size())
    throw ControlError("table build: a worker process failed (" + std::to_string(done) + " of " +
                       std::to_string(starts.size()) + " plans came back)");

  TableBuild out;
  for (size_t i = 0; i < starts.size(); ++i) {
    if (!solved[i]) {
      out.failed.push_back(starts[i]);
      continue;
    }
    ++out.solved;
    out.samples.insert(out.samples.end(), per_start[i].begin(), per_start[i].end());
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

TableInfo tableInfo(const Body& body, const PushTask& task, const TableGrid& grid,
                    const TableBuild& build) {
  TableInfo info;
  info.body_description = body.canonicalDescription();
  info.task = task;
  info.grid_description = grid.describe();
  info.plans_solved = build.solved;
  info.plans_failed = static_cast<int>(build.failed.size());
  return info;
}

}  // namespace point_push
