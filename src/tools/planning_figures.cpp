// `point_push reproduce planning`: the thesis's point-contact planning results (Sec. 3.3.1,
// Figs. 3.3-3.6, 3.8-3.12; Tables 3.1-3.7) recomputed with the Ipopt planner and the corrected
// dynamic model, as CSV, PNG (scripts/plot_planning.py) and tables.md beside the thesis's numbers.
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "point_push/planning/push_planner.h"
#include "point_push/planning/rolling_problem.h"

namespace point_push {
namespace cli {
namespace {

PlanRequest thesisCase(const Eigen::Vector3d& goal, int segments, double speed = 0.1,
                       double max_angle = 0.45) {
  PlanRequest r;
  r.goal = goal;
  r.task.speed = speed;
  r.task.segments = segments;
  r.task.max_angle = max_angle;
  return r;
}

std::string fixed(double v, int digits = 3) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

// Path and inputs of one plan under a series label (Figs. 3.3-3.6, 3.8).
void writePlan(std::ostream& paths, std::ostream& inputs, const std::string& label,
               const PlanResult& p) {
  for (size_t i = 0; i < p.path.size(); i += 5)
    paths << label << ',' << csvNumber(p.path[i](0), 6) << ',' << csvNumber(p.path[i](1), 6) << ','
          << csvNumber(p.path[i](2), 6) << ',' << csvNumber(p.path[i](3), 6) << '\n';
  const double dt = p.final_time / p.angles.size();
  for (size_t k = 0; k < p.angles.size(); ++k)
    inputs << label << ',' << csvNumber(k * dt, 6) << ',' << csvNumber((k + 1) * dt, 6) << ','
           << csvNumber(p.angles[k], 6) << '\n';
}

// Figs. 3.9-3.11: the curved-fence plans (robot angular velocity per segment) under radius labels.
void writeRollingFigure(const std::string& dir, const std::string& name,
                        const std::vector<std::pair<std::string, RollingPlanResult>>& plans) {
  AtomicFile paths(dir + "/" + name + "_path.csv"), inputs(dir + "/" + name + "_input.csv");
  paths.stream() << "series,t,x,y,theta\n";
  inputs.stream() << "series,t_start,t_end,omega\n";
  for (const auto& [label, p] : plans) {
    for (size_t i = 0; i < p.path.size(); i += 5)
      paths.stream() << label << ',' << csvNumber(p.path[i](0), 6) << ','
                     << csvNumber(p.path[i](1), 6) << ',' << csvNumber(p.path[i](2), 6) << ','
                     << csvNumber(p.path[i](3), 6) << '\n';
    const double dt = p.omegas.empty() ? 0.0 : p.final_time / p.omegas.size();
    for (size_t k = 0; k < p.omegas.size(); ++k)
      inputs.stream() << label << ',' << csvNumber(k * dt, 6) << ',' << csvNumber((k + 1) * dt, 6)
                      << ',' << csvNumber(p.omegas[k], 6) << '\n';
  }
  paths.commit();
  inputs.commit();
}

struct Figure {
  std::string name;
  std::vector<std::pair<std::string, PlanResult>> plans;
};

void writeFigure(const std::string& dir, const Figure& f) {
  AtomicFile paths(dir + "/" + f.name + "_path.csv"), inputs(dir + "/" + f.name + "_input.csv");
  paths.stream() << "series,t,x,y,theta\n";
  inputs.stream() << "series,t_start,t_end,phi\n";
  for (const auto& [label, p] : f.plans) writePlan(paths.stream(), inputs.stream(), label, p);
  paths.commit();
  inputs.commit();
}

// The open-loop plan replayed on a varied body or speed: final pose error against the goal.
struct Replay {
  std::string label;
  Eigen::Vector3d error;  // dx, dy, dtheta
  double along;           // signed error along the goal heading (over/undershoot) [m]
};

Replay replay(const std::string& label, const Body& body, const PlanRequest& r,
              const PlanResult& plan) {
  const auto path = PushPlanner(body).predict(r, plan.angles, plan.final_time);
  const Eigen::Vector3d e = path.back().segment<3>(1) - r.goal;
  const Eigen::Vector2d heading(std::cos(r.goal(2)), std::sin(r.goal(2)));
  return {label, Eigen::Vector3d(e(0), e(1), std::remainder(e(2), 2 * M_PI)),
          e.head<2>().dot(heading)};
}

std::vector<SupportSpec> supportsWith(const Body& b,
                                      const std::function<void(int, SupportSpec&)>& change) {
  std::vector<SupportSpec> s = b.supportSpecs();
  for (size_t i = 0; i < s.size(); ++i) change(static_cast<int>(i), s[i]);
  return s;
}

// Figs. 3.3-3.6, 3.8: plans for the symmetric goal against N and speed, and for the asymmetric
// goal. Returns Fig. 3.3's plan (N = 6, 0.1 m/s, |phi| <= 0.45), the one Tables 3.2-3.7 replay.
PlanResult writePlanFigures(const std::string& dir, const PushPlanner& planner,
                            const Eigen::Vector3d& sym, const Eigen::Vector3d& asym) {
  const PlanResult base = planner.plan(thesisCase(sym, 6));
  writeFigure(dir, {"fig3_3", {{"N=6", base}}});
  Figure f34{"fig3_4", {}}, f35{"fig3_5", {}}, f36{"fig3_6", {}}, f38{"fig3_8", {}};
  for (int n : {2, 4, 6, 12, 18})
    f34.plans.emplace_back("N=" + std::to_string(n), planner.plan(thesisCase(sym, n)));
  // [1, 0.1, -0.75] is out of direct reach at |phi| <= 0.45 (see tables.md); the figure uses 0.6.
  f35.plans.emplace_back("|phi|<=0.6", planner.plan(thesisCase(asym, 6, 0.1, 0.6)));
  for (double v : {0.05, 0.1, 0.25, 0.5})
    f36.plans.emplace_back("v=" + csvNumber(v, 6) + " m/s", planner.plan(thesisCase(sym, 6, v)));
  // Fig. 3.8: a perfectly rough contact, no practical limit on the angle (1.5 rad).
  for (double v : {0.1, 0.25, 0.5})
    f38.plans.emplace_back("v=" + csvNumber(v, 6) + " m/s",
                           planner.plan(thesisCase(sym, 6, v, 1.5)));
  for (const Figure* f : {&f34, &f35, &f36, &f38}) writeFigure(dir, *f);
  return base;
}

// Figs. 3.9-3.11: the curved fence, goal [1, 0.3, 0], N = 6, 0.1 m/s, robot radii 50-500 mm.
void writeFenceFigures(const std::string& dir, const Body& box) {
  std::cerr << "      Figs. 3.9-3.11: curved-fence plans for 6 robot radii (about 15 s each)\n";
  std::vector<std::pair<std::string, RollingPlanResult>> fence;
  for (double radius : {0.05, 0.1, 0.2, 0.3, 0.4, 0.5}) {
    RollingPlanRequest q;
    q.robot_radius = radius;
    fence.emplace_back("r=" + std::to_string(static_cast<int>(std::lround(radius * 1000))) + " mm",
                       planRolling(box, q));
    const RollingPlanResult& p = fence.back().second;
    std::cerr << "        " << fence.back().first << ": " << p.message << ", t_f " << p.final_time
              << " s\n";
  }
  writeRollingFigure(dir, "fig3_9", {fence.front()});
  writeRollingFigure(dir, "fig3_10_11", fence);
}

// Table 3.1: one row per N, the symmetric and the asymmetric goal.
struct Timing {
  int n;
  double sym_ms, asym_ms, sym_tf, asym_tf;
  bool sym_ok, asym_ok;
};

// Table 3.1's solve times. `direct` is the planner with the final time bounded (20 s), for the
// asymmetric goal.
std::vector<Timing> solveTimes(const PushPlanner& planner, const PushPlanner& direct,
                               const Eigen::Vector3d& sym, const Eigen::Vector3d& asym) {
  std::vector<Timing> timings;
  for (int n : {2, 3, 4, 5, 6, 7, 12, 18}) {
    // Median of five solves: the times are milliseconds, so a single one is noisy.
    auto median = [&](const PushPlanner& pl, const PlanRequest& r, PlanResult& last) {
      std::vector<double> t;
      for (int i = 0; i < 5; ++i) t.push_back((last = pl.plan(r)).solve_ms);
      std::sort(t.begin(), t.end());
      return t[2];
    };
    PlanResult s, a;
    Timing t{n, median(planner, thesisCase(sym, n), s), 0.0, 0.0, 0.0, false, false};
    t.sym_tf = s.final_time, t.sym_ok = s.success;
    t.asym_ms = median(direct, thesisCase(asym, n, 0.1, 0.6), a);
    t.asym_tf = a.final_time, t.asym_ok = a.success;
    timings.push_back(t);
  }
  return timings;
}

// One of Tables 3.2-3.7: its title and its rows.
using ReplayTable = std::pair<std::string, std::vector<Replay>>;

// Tables 3.2-3.7 and Fig. 3.12: `base` (the N = 6 plan for `sym`) replayed open loop on a varied
// speed, floor friction, mass, inertia, support pattern and one support's friction.
std::vector<ReplayTable> replayTables(const std::string& dir, const Body& box,
                                      const PlanResult& base, const Eigen::Vector3d& sym) {
  const PlanRequest r6 = thesisCase(sym, 6);
  std::vector<ReplayTable> tables;
  {
    std::vector<Replay> t;
    Figure f312{"fig3_12", {}};
    for (double v : {0.05, 0.1, 0.25, 0.5, 0.75, 1.0}) {
      PlanRequest rv = r6;
      rv.task.speed = v;
      // Same angles over the same distance: the segments last v0/v as long.
      PlanResult at_v = base;
      at_v.final_time = base.final_time * 0.1 / v;
      t.push_back(replay(csvNumber(v, 6), box, rv, at_v));
      at_v.path = PushPlanner(box).predict(rv, base.angles, at_v.final_time);
      f312.plans.emplace_back("v=" + csvNumber(v, 6) + " m/s", at_v);
    }
    writeFigure(dir, f312);
    tables.emplace_back("Table 3.2: pushing speed [m/s]", t);
  }
  {
    std::vector<Replay> t;
    for (double mu : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7})
      t.push_back(replay(
          csvNumber(mu, 6),
          box.withSupports(supportsWith(box, [&](int, SupportSpec& s) { s.mu = mu; })), r6, base));
    tables.emplace_back("Table 3.3: floor friction coefficient", t);
  }
  {
    std::vector<Replay> t;
    for (double m : {0.5, 1.0, 2.0, 3.0, 4.0, 5.0})
      t.push_back(replay(csvNumber(m, 6), box.withDensityScaled(m / box.mass()), r6, base));
    tables.emplace_back("Table 3.4: mass [kg] (density scaled)", t);
  }
  {
    std::vector<Replay> t;
    for (double i : {0.003, 0.013, 0.030, 0.053, 0.083})
      t.push_back(replay(csvNumber(i, 6), box.withInertia(i), r6, base));
    tables.emplace_back("Table 3.5: moment of inertia [kg m^2]", t);
  }
  {
    std::vector<Replay> t;
    for (double side : {0.1, 0.2, 0.3, 0.4, 0.5})
      t.push_back(replay(
          csvNumber(side, 6),
          box.withSupports(supportsWith(
              box, [&](int, SupportSpec& s) { s.position = s.position.cwiseSign() * side / 2; })),
          r6, base));
    tables.emplace_back("Table 3.6: support pattern side [m]", t);
  }
  {
    // Fig. 3.13's labels: F1..F4 are config/box.yaml's supports in order (front left, back left,
    // back right, front right).
    std::vector<Replay> t;
    for (double mu : {0.4, 0.2})
      for (int k = 0; k < 4; ++k)
        t.push_back(replay("F" + std::to_string(k + 1) + " mu=" + csvNumber(mu, 6),
                           box.withSupports(supportsWith(box,
                                                         [&](int i, SupportSpec& s) {
                                                           if (i == k) s.mu = mu;
                                                         })),
                           r6, base));
    tables.emplace_back("Table 3.7: one support's friction coefficient", t);
  }
  return tables;
}

// tables.md: Table 3.1 (with `asym045`, the asymmetric goal at |phi| <= 0.45, as the reason for
// 0.6) and Tables 3.2-3.7, each beside the thesis's numbers.
void writeTablesMarkdown(const std::string& dir, const std::vector<Timing>& timings,
                         const PlanResult& asym045, const std::vector<ReplayTable>& tables) {
  AtomicFile md(dir + "/tables.md");
  std::ostream& os = md.stream();
  os << "# Planning results (thesis Sec. 3.3.1) recomputed\n\n"
     << "Ipopt with exact sensitivities over the corrected dynamic model (`point_push reproduce "
        "planning`).\n"
     << "Default box (Table 2.2), contact at the face centre, start [0 0 0], 0.1 m/s, |phi| <= "
        "0.45 rad.\n\n"
     << "## Table 3.1: solve time against the number of segments\n\n"
     << "The thesis gives times relative to N = 6 (Nelder-Mead over SimMechanics). Here: median of "
        "five\n"
     << "solves on this machine, and relative to N = 6. The asymmetric goal [1, 0.1, -0.75] is "
        "solved with\n"
     << "|phi| <= 0.6 and t_f <= 20 s: at 0.45 it is out of direct reach (closest pose "
     << fixed(asym045.final_pose(0)) << ", " << fixed(asym045.final_pose(1)) << ", "
     << fixed(asym045.final_pose(2)) << "; heading error " << fixed(asym045.terminal_error(2))
     << " rad).\n\n"
     << "| N | symmetric [ms] | (%) | thesis (%) | t_f [s] | asymmetric [ms] | (%) | thesis (%) | "
        "t_f [s] |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  const std::map<int, std::pair<std::string, std::string>> thesis31 = {
      {2, {"31", "-"}},    {3, {"43", "-"}},    {4, {"76", "148"}},   {5, {"81", "69"}},
      {6, {"100", "100"}}, {7, {"139", "240"}}, {12, {"444", "503"}}, {18, {"611", "689"}}};
  double sym6 = 1.0, asym6 = 1.0;
  for (const auto& t : timings)
    if (t.n == 6) sym6 = t.sym_ms, asym6 = t.asym_ms;
  for (const auto& t : timings)
    os << "| " << t.n << " | " << fixed(t.sym_ms, 1) << (t.sym_ok ? "" : " (failed)") << " | "
       << fixed(100 * t.sym_ms / sym6, 0) << " | " << thesis31.at(t.n).first << " | "
       << fixed(t.sym_tf, 3) << " | " << fixed(t.asym_ms, 1) << (t.asym_ok ? "" : " (failed)")
       << " | " << fixed(100 * t.asym_ms / asym6, 0) << " | " << thesis31.at(t.n).second << " | "
       << fixed(t.asym_tf, 3) << " |\n";
  os << "\n## Tables 3.2-3.7: the N = 6 plan executed open loop on a different system\n\n"
     << "Errors of the final pose against the goal [1, 0.3, 0]: along = signed error along the "
        "goal heading\n"
     << "(over/undershoot, the thesis's \"linear error\"), dy lateral, dtheta heading. The plan "
        "itself reaches\n"
     << "the goal to 1e-6 in the model it was planned on (the thesis's nominal rows show its own\n"
     << "planner-vs-simulator error of -0.010 m, 0.012 rad).\n";
  const std::vector<std::vector<std::string>> thesis_rows = {
      {"-0.003, 0.010", "-0.010, 0.012", "-0.026, 0.006", "-0.042, 0.030", "-0.232, 0.001",
       "-0.225, 0.015"},
      {"-0.018, 0.011", "-0.012, 0.011", "-0.010, 0.012", "-0.009, 0.012", "-0.009, 0.012",
       "-0.007, 0.015", "-0.001, 0.009"},
      {"-0.010, 0.012", "-0.010, 0.012", "-0.010, 0.012", "-0.010, 0.012", "-0.010, 0.012",
       "-0.010, 0.012"},
      {"-0.010, 0.012", "-0.010, 0.012", "-0.010, 0.012", "-0.010, 0.012", "-0.006, 0.009"},
      {"-0.100, 0.014", "-0.056, 0.042", "-0.010, 0.012", "0.076, 0.077", "0.125, 0.248"},
      {"0.039, 0.089", "-0.087, 0.002", "-0.068, 0.004", "0.032, 0.075", "-0.089, 0.005",
       "0.036, 0.084", "0.066, 0.087", "-0.118, 0.024"}};
  for (size_t k = 0; k < tables.size(); ++k) {
    os << "\n### " << tables[k].first
       << "\n\n| value | along [m] | dy [m] | dtheta [rad] | thesis (linear, rotational) "
          "|\n|---|---|---|---|---|\n";
    for (size_t i = 0; i < tables[k].second.size(); ++i) {
      const Replay& rp = tables[k].second[i];
      os << "| " << rp.label << " | " << fixed(rp.along) << " | " << fixed(rp.error(1)) << " | "
         << fixed(rp.error(2)) << " | " << (i < thesis_rows[k].size() ? thesis_rows[k][i] : "-")
         << " |\n";
    }
  }
  md.commit();
}

void writeTablesCsv(const std::string& dir, const std::vector<ReplayTable>& tables) {
  AtomicFile csv(dir + "/tables_3_2_to_3_7.csv");
  csv.stream() << "table,value,along,dx,dy,dtheta\n";
  for (const auto& [name, rows] : tables)
    for (const auto& rp : rows)
      csv.stream() << '"' << name << "\"," << rp.label << ',' << csvNumber(rp.along, 6) << ','
                   << csvNumber(rp.error(0), 6) << ',' << csvNumber(rp.error(1), 6) << ','
                   << csvNumber(rp.error(2), 6) << '\n';
  csv.commit();
}

}  // namespace

int reproducePlanning(const std::string& dir, bool plots) {
  const Body box = Body::thesisBox();
  const PushPlanner planner(box);
  const Eigen::Vector3d sym(1.0, 0.3, 0.0), asym(1.0, 0.1, -0.75);

  std::cerr << "[1/4] Figs. 3.3-3.6, 3.8: plans\n";
  const PlanResult base = writePlanFigures(dir, planner, sym, asym);
  writeFenceFigures(dir, box);

  std::cerr << "[2/4] Table 3.1: solve times against N\n";
  PlannerOptions limited;
  limited.max_final_time = 20.0;
  const PushPlanner direct(box, limited);
  const std::vector<Timing> timings = solveTimes(planner, direct, sym, asym);
  const PlanResult asym045 = direct.plan(thesisCase(asym, 6, 0.1, 0.45));

  std::cerr << "[3/4] Tables 3.2-3.7, Fig. 3.12: the N = 6 plan replayed on varied systems\n";
  const std::vector<ReplayTable> tables = replayTables(dir, box, base, sym);

  std::cerr << "[4/4] tables.md\n";
  writeTablesMarkdown(dir, timings, asym045, tables);
  writeTablesCsv(dir, tables);
  if (!plots) return 0;
  if (!runPlotScript("plot_planning.py", dir)) return 1;
  std::cerr << "figures: " << dir << "/fig3_*.png, tables: " << dir << "/tables.md\n";
  return 0;
}

}  // namespace cli
}  // namespace point_push
